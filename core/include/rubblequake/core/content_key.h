#pragma once
// The key of a cache entry (docs/pipeline.md, "Caches"): a 64-bit FNV-1a hash of the canonical
// description of every input that made the entry, written as 16 hex digits.  FNV-1a is stable
// across runs, compilers and machines (no std::hash), so a cache filled on one machine is found
// on another.  One definition for every cache: transfer tables, meshes and prepared beds.
#include <cstdint>
#include <string>
#include <string_view>

namespace rubblequake {

/// The FNV-1a offset basis (the hash of nothing).
inline constexpr std::uint64_t kFnv1aBasis = 1469598103934665603ull;

/// FNV-1a (64 bit) of `bytes`, continuing from `h` (chain several inputs by passing the hash of
/// the previous ones).
std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = kFnv1aBasis);

/// `h` as 16 lower-case hex digits, the form of a key in a cache file name.
std::string hex_key(std::uint64_t h);

/// hex_key(fnv1a64(bytes)): the key of a cache entry described by one canonical text.
inline std::string content_key(std::string_view bytes) { return hex_key(fnv1a64(bytes)); }

}  // namespace rubblequake
