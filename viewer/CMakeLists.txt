vehicles_module(viewer vehicles::sim)

# The page's files, compiled in: `vehicles view` needs nothing from the source tree at run time.
set(page ${CMAKE_CURRENT_SOURCE_DIR}/page)
set(assets ${CMAKE_CURRENT_BINARY_DIR}/assets)
file(MAKE_DIRECTORY ${assets})
add_custom_command(
  OUTPUT ${assets}/page_assets.cpp ${assets}/page_assets.h
  COMMAND ${CMAKE_COMMAND} -DOUT=${assets} -DNAMESPACE=vehicles::viewer::assets
          "-DFILES=kIndexHtml=${page}/index.html\;kViewerCss=${page}/viewer.css\;kViewerJs=${page}/viewer.js"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${page}/index.html ${page}/viewer.css ${page}/viewer.js
          ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the replay page")
target_sources(vehicles_viewer PRIVATE ${assets}/page_assets.cpp)
target_include_directories(vehicles_viewer PRIVATE ${assets})
