#pragma once
// Checks every YAML document baton reads, before its keys are interpreted: map keys are plain
// scalars and appear once per map (yaml-cpp keeps duplicates silently), and every scalar is valid
// UTF-8 (names and labels end up in JSON, CSV and the terminal). Private to the library (src/).

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "baton/error.hpp"

namespace baton::common {

/// Whether `s` is well-formed UTF-8 (no overlong forms, no surrogates, at most U+10FFFF).
inline bool valid_utf8(std::string_view s) noexcept {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    unsigned min = 0, code = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      n = 1, min = 0x80, code = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2, min = 0x800, code = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3, min = 0x10000, code = c & 0x07;
    } else {
      return false;
    }
    if (i + n >= s.size()) return false;  // truncated sequence
    for (std::size_t k = 1; k <= n; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xC0) != 0x80) return false;
      code = (code << 6) | (cc & 0x3F);
    }
    if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

/// Throws baton::Error "SOURCE:LINE: key 'a.b[2].c': ..." for a duplicate or non-scalar map key or
/// a scalar that is not valid UTF-8, anywhere in `root`.
inline void check_yaml(const YAML::Node& root, std::string_view source) {
  struct Item {
    YAML::Node node;
    std::string path;
  };
  std::vector<Item> stack{{root, ""}};
  const auto fail = [&](const YAML::Node& at, const std::string& path, const std::string& what) {
    const YAML::Mark mark = at.Mark();
    std::string message(source);
    if (!mark.is_null()) message.append(":").append(std::to_string(mark.line + 1));
    message.append(": ");
    if (!path.empty()) message.append("key '").append(path).append("': ");
    message.append(what);
    throw Error(message);
  };
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    const YAML::Node& node = item.node;
    if (node.IsScalar()) {
      if (!valid_utf8(node.Scalar())) fail(node, item.path, "not valid UTF-8");
    } else if (node.IsSequence()) {
      for (std::size_t i = 0; i < node.size(); ++i)
        stack.push_back({node[i], item.path + "[" + std::to_string(i) + "]"});
    } else if (node.IsMap()) {
      std::set<std::string> keys;
      for (const auto& entry : node) {
        if (!entry.first.IsScalar()) fail(entry.first, item.path, "a map key must be a plain name");
        const std::string& key = entry.first.Scalar();
        const std::string path = item.path.empty() ? key : item.path + "." + key;
        if (!valid_utf8(key)) fail(entry.first, item.path, "a key is not valid UTF-8");
        if (!keys.insert(key).second) fail(entry.first, path, "appears twice");
        stack.push_back({entry.second, path});
      }
    }
  }
}

/// Parses `yaml` and checks it (check_yaml); throws baton::Error "SOURCE: not valid YAML: ..."
/// for text yaml-cpp cannot parse.
inline YAML::Node load_yaml(std::string_view yaml, std::string_view source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::Exception& e) {
    throw Error(std::string(source) + ": not valid YAML: " + e.what());
  }
  check_yaml(root, source);
  return root;
}

}  // namespace baton::common
