#pragma once
// An ensemble member's member.json read into a MemberResult (ensemble.h).  Internal to the
// pipeline: the one reader of the member keys that stage_shake writes.
#include <nlohmann/json.hpp>

#include "rubblequake/pipeline/ensemble.h"

namespace rubblequake::pipeline {

/// RunError naming `where` when a key is missing or of the wrong type.
MemberResult member_result_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace rubblequake::pipeline
