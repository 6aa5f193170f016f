vehicles_module(viewer vehicles::sim)

# The page's files, compiled in: `vehicles view` needs nothing from the source tree at run time.
# The script is one classic script (page/index.html wraps it in one function scope) made of the
# files of page/js/ in this order: each may use what the files before it declare.
set(page ${CMAKE_CURRENT_SOURCE_DIR}/page)
set(script_parts constants decode model layout draw_world draw_sensors draw_robots timeline
    controls robot_panel legend test_api start)
list(TRANSFORM script_parts PREPEND ${page}/js/)
list(TRANSFORM script_parts APPEND .js)
list(JOIN script_parts "+" script)
set(assets ${CMAKE_CURRENT_BINARY_DIR}/assets)
file(MAKE_DIRECTORY ${assets})
add_custom_command(
  OUTPUT ${assets}/page_assets.cpp ${assets}/page_assets.h
  COMMAND ${CMAKE_COMMAND} -DOUT=${assets} -DNAMESPACE=vehicles::viewer::assets
          "-DFILES=kIndexHtml=${page}/index.html\;kViewerCss=${page}/viewer.css\;kViewerJs=${script}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${page}/index.html ${page}/viewer.css ${script_parts}
          ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the replay page")
target_sources(vehicles_viewer PRIVATE ${assets}/page_assets.cpp)
target_include_directories(vehicles_viewer PRIVATE ${assets})
