#include "vehicles/core/errors.h"

#include <algorithm>
#include <cctype>
#include <iterator>
#include <stdexcept>

namespace vehicles {

namespace {
// A part of a message cut to about `limit` bytes (at a character boundary) with its full length
// said, so that a message never grows with the user's text (a 1 MB key gave a 2 MB message):
// 240 for the file and the pointer, 1000 for what was found (which may explain at length).
std::string shortened(const std::string& text, std::size_t limit = 240) {
  if (text.size() <= limit) return text;
  std::size_t cut = limit - 40;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;  // (UTF-8)
  return text.substr(0, cut) + "... (" + std::to_string(text.size()) + " characters)";
}

std::string formatMessage(const std::string& file, const std::string& pointer,
                          const std::string& expected, const std::string& found) {
  std::string where = file.empty() ? std::string("<inline>") : shortened(file);
  where += ": at ";
  where += pointer.empty() ? std::string("the document root") : shortened(pointer);
  return where + ": expected " + shortened(expected, 2000) + ", found " + shortened(found, 1000);
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}
}  // namespace

ConfigError::ConfigError(std::string file, std::string pointer, std::string expected,
                         std::string found)
    : std::runtime_error(formatMessage(file, pointer, expected, found)),
      file_(std::move(file)),
      pointer_(std::move(pointer)),
      expected_(std::move(expected)),
      found_(std::move(found)) {}

ConfigError ConfigError::all(std::vector<ConfigError> errors, std::size_t also_omitted) {
  if (errors.empty()) throw std::logic_error("ConfigError::all of no errors");
  std::vector<ConfigError> flat;  // (each error's own "more" joins the list)
  std::size_t omitted = also_omitted;
  for (ConfigError& e : errors) {
    std::vector<ConfigError> more = std::move(e.more_);
    omitted += e.omitted_;
    e.more_.clear();
    e.omitted_ = 0;
    e.refreshMessage();
    flat.push_back(std::move(e));
    for (ConfigError& m : more) flat.push_back(std::move(m));
  }
  if (flat.size() > kShown) {
    omitted += flat.size() - kShown;
    flat.erase(flat.begin() + kShown, flat.end());
  }
  ConfigError first = std::move(flat.front());
  first.more_.assign(std::make_move_iterator(flat.begin() + 1),
                     std::make_move_iterator(flat.end()));
  first.omitted_ = omitted;
  first.refreshMessage();
  return first;
}

void ConfigError::refreshMessage() {
  std::string text = formatMessage(file_, pointer_, expected_, found_);
  for (const Inclusion& i : chain_) {
    text += "\n  included from " + (i.file.empty() ? std::string("<inline>") : shortened(i.file)) +
            " at " + (i.pointer.empty() ? std::string("the document root") : shortened(i.pointer));
  }
  for (const ConfigError& m : more_) text += std::string("\n") + m.what();
  if (omitted_ > 0) {
    text += "\n... and " + std::to_string(omitted_) + " more error" + (omitted_ == 1 ? "" : "s") +
            " (the first " + std::to_string(1 + more_.size()) + " are shown)";
  }
  static_cast<std::runtime_error&>(*this) = std::runtime_error(text);
}

template <class Change>
ConfigError ConfigError::eachChanged(Change change) const {
  ConfigError e = *this;
  change(e, true);
  for (ConfigError& m : e.more_) {
    change(m, false);
    m.refreshMessage();
  }
  e.refreshMessage();  // (after the others: its message holds theirs)
  return e;
}

ConfigError ConfigError::inFile(const std::string& file) const {
  return eachChanged([&](ConfigError& e, bool first) {
    if (first || e.file_.empty()) e.file_ = file;
  });
}

ConfigError ConfigError::movedInto(const std::string& file, const std::string& prefix) const {
  return eachChanged([&](ConfigError& e, bool) {
    e.file_ = file;
    e.pointer_ = prefix + e.pointer_;
  });
}

ConfigError ConfigError::includedFrom(const std::string& file, const std::string& pointer) const {
  return eachChanged([&](ConfigError& e, bool) { e.chain_.push_back({file, pointer}); });
}

void ErrorList::add(ConfigError error) {
  // (an error carrying more of its own is kept: ConfigError::all caps the whole)
  if (errors_.size() < ConfigError::kShown) {
    errors_.push_back(std::move(error));
  } else {
    dropped_ += 1 + error.more().size() + error.omitted();
  }
}

void ErrorList::throwIfAny() const {
  if (!errors_.empty()) throw ConfigError::all(errors_, dropped_);
}

std::string describe(const nlohmann::json& value) {
  using Type = nlohmann::json::value_t;
  switch (value.type()) {
    case Type::null:
      return "null";
    case Type::boolean:
      return std::string("the boolean ") + (value.get<bool>() ? "true" : "false");
    case Type::string: {
      std::string s = value.get<std::string>();
      if (s.size() > 60) s = s.substr(0, 57) + "...";
      return "the string " + nlohmann::json(s).dump();
    }
    case Type::number_integer:
    case Type::number_unsigned:
    case Type::number_float:
      return "the number " + value.dump();
    case Type::array:
      return "an array of " + std::to_string(value.size()) +
             (value.size() == 1 ? " element" : " elements");
    case Type::object: {
      if (value.empty()) return "an empty object";
      std::vector<std::string> keys;
      for (const auto& item : value.items()) {
        if (keys.size() == 4) {
          keys.push_back("...");
          break;
        }
        keys.push_back(item.key());
      }
      return "an object with keys " + joinNames(keys);
    }
    default:
      return "an unsupported value";
  }
}

std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  // A name written without its unit ("yaw" for "yaw_rad") is that name.
  for (const auto& candidate : candidates) {
    const std::string c = lower(candidate);
    if (!word.empty() && c.size() > word.size() + 1 && c.rfind(lower(word) + "_", 0) == 0 &&
        c.find('_', word.size() + 1) == std::string::npos) {
      return candidate;
    }
  }
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& candidate : candidates) {
    std::size_t d = editDistance(lower(word), lower(candidate));
    if (d < best_distance) {
      best_distance = d;
      best = candidate;
    }
  }
  return best;
}

std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string close = closestMatch(word, candidates);
  return close.empty() ? std::string() : " (did you mean \"" + close + "\"?)";
}

std::string didYouMeanOrPlugin(const std::string& word,
                               const std::vector<std::string>& candidates) {
  const std::string close = didYouMean(word, candidates);
  return close.empty() ? " (if a plug-in defines it, load its library with --plugin PATH or the "
                         "document's \"plugins\" list)"
                       : close;
}

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

}  // namespace vehicles
