// The run state of DIR.partial (rubblequake/pipeline/run_state.h): the manifest of the stages
// with their keys, and the one place that decides whether a stage is reused or run again.
#include "rubblequake/pipeline/run_state.h"

#include <nlohmann/json.hpp>
#include <sstream>

#include "rubblequake/core/content_key.h"
#include "rubblequake/output/output.h"

namespace fs = std::filesystem;

namespace rubblequake::pipeline {
namespace {

using ojson = nlohmann::ordered_json;

std::string trim(const std::string& t) {
  const auto a = t.find_first_not_of(" \t\r");
  if (a == std::string::npos) return std::string();
  return t.substr(a, t.find_last_not_of(" \t\r") - a + 1);
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) v.push_back(line);
  return v;
}

}  // namespace

const StageRecord* RunManifest::find(const std::string& name) const {
  for (const auto& r : stages)
    if (r.name == name) return &r;
  return nullptr;
}

void RunManifest::set(const StageRecord& record) {
  for (auto& r : stages)
    if (r.name == record.name) {
      r = record;
      return;
    }
  stages.push_back(record);
}

std::string RunManifest::text() const {
  ojson j;
  j["format"] = kRunStateFormat;
  j["preset"] = preset;
  ojson list = ojson::array();
  for (const auto& r : stages)
    list.push_back(ojson{{"name", r.name}, {"key", r.key}, {"status", r.finished ? "finished" : "started"},
                         {"inputs", lines_of(r.inputs)}});
  j["stages"] = list;
  return j.dump(2) + "\n";
}

RunManifest RunManifest::parse(const std::string& text, bool* ok) {
  RunManifest m;
  if (ok) *ok = false;
  const ojson j = ojson::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("format", 0) != kRunStateFormat || !j.contains("stages") ||
      !j["stages"].is_array())
    return m;
  m.preset = j.value("preset", std::string());
  for (const auto& s : j["stages"]) {
    if (!s.is_object() || !s.contains("name") || !s.contains("key")) return RunManifest{};
    StageRecord r;
    r.name = s["name"].get<std::string>();
    r.key = s["key"].get<std::string>();
    r.finished = s.value("status", std::string()) == "finished";
    if (s.contains("inputs") && s["inputs"].is_array())
      for (const auto& l : s["inputs"]) r.inputs += l.get<std::string>() + "\n";
    m.stages.push_back(std::move(r));
  }
  if (ok) *ok = true;
  return m;
}

void RunManifest::write(const fs::path& file) const { output::write_file_atomically(file.string(), text()); }

std::string stage_key(const std::string& name, const std::string& inputs) {
  return content_key("rubblequake run stage " + name + ", run-state format " + std::to_string(kRunStateFormat) + "\n" +
                     inputs);
}

std::vector<std::pair<std::string, std::string>> parameter_entries(const std::string& prm_text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::vector<std::string> path;
  for (std::string line : lines_of(prm_text)) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    line = trim(line);
    if (line.empty()) continue;
    if (line.rfind("subsection ", 0) == 0) {
      path.push_back(trim(line.substr(11)));
    } else if (line == "end") {
      if (!path.empty()) path.pop_back();
    } else if (line.rfind("set ", 0) == 0) {
      const auto eq = line.find('=');
      const std::string name = trim(line.substr(4, eq == std::string::npos ? std::string::npos : eq - 4));
      const std::string value = eq == std::string::npos ? std::string() : trim(line.substr(eq + 1));
      std::string full;
      for (const auto& p : path) full += p + "/";
      out.emplace_back(full + name, value);
    }
  }
  return out;
}

std::string entries_text(const std::vector<std::pair<std::string, std::string>>& entries,
                         const std::vector<std::string>& paths) {
  std::string out;
  for (const auto& [name, value] : entries)
    for (const auto& p : paths)
      if (name == p || name.rfind(p + "/", 0) == 0) {
        out += name + " = " + value + "\n";
        break;
      }
  return out;
}

RunState::RunState(fs::path partial, bool resume, bool writer, RunManifest previous, std::string preset, Hooks hooks)
    : partial_(std::move(partial)), resume_(resume), writer_(writer), previous_(std::move(previous)), hooks_(std::move(hooks)) {
  // A resume keeps the records of the stages it has not reached yet: each is reused later only
  // if its key is still the same, so a record of another key is harmless until replaced.
  if (resume_) current_ = previous_;
  current_.preset = std::move(preset);
}

void RunState::write() const {
  if (writer_) current_.write(file());
}

RunState::Outcome RunState::run(const Stage& stage) {
  auto log = [&](const std::string& line) {
    if (hooks_.log) hooks_.log(line);
  };
  Outcome o;
  const std::string inputs = stage.inputs ? stage.inputs() : std::string();
  o.key = stage_key(stage.name, inputs);
  const StageRecord* before = resume_ ? previous_.find(stage.name) : nullptr;
  const bool same_key = before && before->key == o.key;
  if (same_key && before->finished) {
    bool loaded = stage.load ? stage.load() : false;
    if (hooks_.all) loaded = hooks_.all(loaded);
    if (loaded) {
      log("resume: " + stage.name + " reused (key " + o.key + ")");
      o.reused = true;
      return o;
    }
    log("resume: " + stage.name + " runs again (key " + o.key + "; its product is not kept in DIR.partial)");
  } else if (same_key) {
    log("resume: " + stage.name + " continued (key " + o.key + ", interrupted)");
  } else if (resume_) {
    log("resume: " + stage.name + " runs again (key " + o.key +
        (before ? ", was " + before->key + ": its inputs changed)" : ", not run before)"));
  }
  o.continued = same_key && !before->finished;
  if (resume_ && !o.continued) {  // nothing of another key (or of an unreadable product) is read
    if (writer_ && stage.discard) stage.discard();
    if (hooks_.sync) hooks_.sync();
  }
  StageRecord r{stage.name, o.key, false, inputs};
  current_.set(r);
  write();
  stage.run(o.continued);
  r.finished = true;
  current_.set(r);
  write();
  return o;
}

}  // namespace rubblequake::pipeline
