# The page of `sylva view` (issue 11) and three.js from npm (committed package-lock.json, not
# vendored) into <build>/viewer, beside the binary, where sylva view looks for it.
add_custom_target(sylva_web ALL
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/setup.sh ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/viewer
  COMMENT "viewer page and three.js (npm ci) into ${PROJECT_BINARY_DIR}/viewer"
  VERBATIM)
