#include <stdexcept>
#include <string>
#include <string_view>

#include "page_assets.h"
#include "vehicles/viewer/replay.h"

namespace vehicles::viewer {

namespace {

// Replaces the one occurrence of marker in page by text.
void fill(std::string& page, std::string_view marker, std::string_view text) {
  const std::size_t at = page.find(marker);
  if (at == std::string::npos || page.find(marker, at + 1) != std::string::npos) {
    throw std::logic_error("viewer/page/index.html must hold " + std::string(marker) + " once");
  }
  page.replace(at, marker.size(), text);
}

}  // namespace

std::string replayPage(const Json& document) {
  // Inside <script>, "</" could end the element early; JSON allows "<\/" for it.
  const std::string json = document.dump();
  std::string data;
  data.reserve(json.size());
  for (std::size_t i = 0; i < json.size(); ++i) {
    data.push_back(json[i]);
    if (json[i] == '<' && i + 1 < json.size() && json[i + 1] == '/') data.push_back('\\');
  }
  std::string page(assets::kIndexHtml);
  fill(page, "/*@VEHICLES_CSS@*/", assets::kViewerCss);
  fill(page, "/*@VEHICLES_JS@*/", assets::kViewerJs);
  fill(page, "@VEHICLES_DATA@", data);
  return page;
}

}  // namespace vehicles::viewer
