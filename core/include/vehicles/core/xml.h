// Text made safe for XML (SVG, HTML) content and attribute values: & < > " ' escaped. Shared by
// the experiment's plots and the viewer's snapshots.
#pragma once

#include <string>

namespace vehicles {

std::string escapeXml(const std::string& text);

}  // namespace vehicles
