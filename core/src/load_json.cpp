// Reading a JSON document from a file: syntax errors at line and column, duplicate keys and
// nesting past a limit refused at their JSON pointer; a file another document names, whose
// absence is that document's mistake.
#include <set>

#include "vehicles/core/controller.h"
#include "vehicles/core/document_plugins.h"
#include "vehicles/core/errors.h"
#include "vehicles/core/files.h"

namespace vehicles {

namespace {

// Objects and arrays nested deeper than this are refused: copying and walking such a document
// recurses once per level, and a file nested some thousands deep (no configuration is) would
// overflow the stack rather than be reported.
constexpr std::size_t kMaxJsonDepth = 256;

// Keeps a JSON pointer of the parser's position, to name duplicate keys (and to refuse nesting
// deeper than kMaxJsonDepth).
class DuplicateKeyCheck {
 public:
  explicit DuplicateKeyCheck(std::string file) : file_(std::move(file)) {}

  bool operator()(int, Json::parse_event_t event, Json& parsed) {
    using Event = Json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
        if (frames_.size() == kMaxJsonDepth) {
          throw ConfigError(
              file_, pointer().to_string(),
              "objects and arrays nested at most " + std::to_string(kMaxJsonDepth) + " levels deep",
              "a deeper " + std::string(event == Event::array_start ? "array" : "object"));
        }
        frames_.push_back({event == Event::array_start, 0, {}, {}});
        break;
      case Event::object_end:
      case Event::array_end:
        frames_.pop_back();
        break;
      case Event::key: {
        Frame& top = frames_.back();
        top.key = parsed.get<std::string>();
        if (!top.keys.insert(top.key).second) {
          throw ConfigError(file_, pointer().to_string(), "each key once per object",
                            "the key \"" + top.key + "\" a second time");
        }
        break;
      }
      case Event::value:
        if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
        break;
    }
    return true;
  }

 private:
  struct Frame {
    bool array;
    std::size_t index;  // elements seen so far (arrays)
    std::set<std::string> keys;
    std::string key;  // current key (objects)
  };
  JsonPointer pointer() const {
    JsonPointer p;
    for (const auto& f : frames_) p = f.array ? p / (f.index - 1) : p / f.key;
    return p;
  }
  std::string file_;
  std::vector<Frame> frames_;
};

// An error about the file at path itself, said as the mistake of the key naming it; any other
// error (inside the file) as it is.
ConfigError asReferenceError(const ConfigError& e, const std::string& path,
                             const std::string& referrer, const std::string& pointer,
                             const std::string& what) {
  if (e.file() != path || !e.pointer().empty() || e.expected().rfind("a JSON file", 0) != 0) {
    return e;
  }
  return ConfigError(referrer, pointer, what + " (" + path + ")", e.found());
}

}  // namespace

Json loadReferencedJson(const std::string& path, const std::string& referrer,
                        const std::string& pointer, const std::string& what) {
  try {
    return loadJsonFile(path);
  } catch (const ConfigError& e) {
    throw asReferenceError(e, path, referrer, pointer, what);
  }
}

void checkReferencedFile(const std::string& path, const std::string& referrer,
                         const std::string& pointer, const std::string& what) {
  try {
    checkRegularFile(path, kMaxDocumentBytes, "a JSON file");
  } catch (const ConfigError& e) {
    throw asReferenceError(e, path, referrer, pointer, what);
  }
}

namespace {

Json parseJsonFile(const std::string& path) {
  const std::string text = readRegularFile(path, kMaxDocumentBytes, "a JSON file");
  try {
    return Json::parse(text, DuplicateKeyCheck(path));
  } catch (const Json::parse_error& e) {
    // Turn the byte offset into line and column.
    const std::size_t end = std::min<std::size_t>(e.byte, text.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < end; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    if (auto colon = what.rfind(": "); colon != std::string::npos) what = what.substr(colon + 2);
    throw ConfigError(path, "", "valid JSON",
                      "a syntax error at line " + std::to_string(line) + ", column " +
                          std::to_string(column) + ": " + what);
  } catch (const Json::out_of_range& e) {
    // nlohmann refuses numbers beyond the range of a double (e.g. 1e999).
    std::string what = e.what();
    if (auto bracket = what.find("] "); bracket != std::string::npos)
      what = what.substr(bracket + 2);
    throw ConfigError(path, "", "valid JSON with numbers a double can hold", what);
  }
}

}  // namespace

// A document's plug-ins load before it is read, so that its types are known when it is checked.
Json loadJsonFile(const std::string& path) {
  Json document = parseJsonFile(path);
  loadDocumentPlugins(document, path);
  return document;
}

}  // namespace vehicles
