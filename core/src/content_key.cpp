#include "rubblequake/core/content_key.h"

#include <cstdio>

namespace rubblequake {

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h) {
  for (unsigned char ch : bytes) h = (h ^ ch) * 1099511628211ull;
  return h;
}

std::string hex_key(std::uint64_t h) {
  char key[17];
  std::snprintf(key, sizeof key, "%016llx", static_cast<unsigned long long>(h));
  return key;
}

}  // namespace rubblequake
