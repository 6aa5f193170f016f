# The replay page's real-browser test (viewer.test.mjs, docs/viewer.md): node drives Debian's
# Chromium, headless, through playwright-core from this folder's node_modules (installed from
# the committed package-lock.json by `npm ci` here, as `bash scripts/bootstrap test` does; no
# browser is downloaded). Without node_modules the test fails saying so. It writes its pages,
# traces and screenshots (viewer.png, viewer-side-by-side.png) under out/ of the build folder.
add_test(NAME "browser: viewer"
  COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/viewer.test.mjs
          --cli $<TARGET_FILE:vehicles_cli>
          --source ${PROJECT_SOURCE_DIR}
          --out ${CMAKE_CURRENT_BINARY_DIR}/out
          --screenshot ${CMAKE_CURRENT_BINARY_DIR}/out/viewer.png)
set_tests_properties("browser: viewer" PROPERTIES LABELS browser TIMEOUT 600)
