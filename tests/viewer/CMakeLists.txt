# The replay viewer's browser test (tests/viewer/browser_test.mjs; docs/viewer.md): Node.js runs it,
# playwright-core (viewer/node_modules, `npm ci --prefix viewer`: `make build` does it) drives Debian's
# /usr/bin/chromium. It fails, never skips, when node, the npm packages or the browser are missing.
find_program(UVSWARM_NODE NAMES node nodejs)
if(UVSWARM_NODE)
  add_test(NAME viewer.browser
           COMMAND ${UVSWARM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.mjs --cli $<TARGET_FILE:uvswarm>
                   --source ${PROJECT_SOURCE_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}
                   --screenshot ${CMAKE_CURRENT_BINARY_DIR}/viewer.png
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
else()
  add_test(NAME viewer.browser
           COMMAND sh -c "echo 'viewer.browser: Node.js (node) not found; scripts/install-deps.sh installs it' >&2; exit 1")
endif()
set_tests_properties(viewer.browser PROPERTIES TIMEOUT 300 LABELS viewer)
