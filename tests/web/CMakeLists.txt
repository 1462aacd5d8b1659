pma_add_test(web_test SOURCES live_runs_test.cpp web_server_test.cpp
  DEPS pma::web pma::metrics pma::optimizer_output PkgConfig::HTTPLIB)

# The page in headless Chromium (Debian's chromium, chromium-driver, python3-selenium) during a paced run over DDS:
# domain 104. Debian's Python: a python3 first on PATH (pyenv) may lack the selenium package.
find_program(PMA_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME web_browser
  COMMAND ${PMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py --pma $<TARGET_FILE:pma>
          --work ${PROJECT_BINARY_DIR}/test_artifacts/web_browser --domain 104
          --scenario ${PROJECT_SOURCE_DIR}/scenarios/03_pma_reference_1.yaml
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(web_browser PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
# The campaign view: `pma optimize CAMPAIGN --http`, then the stored campaign through `pma monitor --http`: domain 105.
add_test(NAME web_browser_campaign
  COMMAND ${PMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py --part campaign --pma $<TARGET_FILE:pma>
          --work ${PROJECT_BINARY_DIR}/test_artifacts/web_browser_campaign --domain 105
          --scenario ${PROJECT_SOURCE_DIR}/scenarios/03_pma_reference_1.yaml
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(web_browser_campaign PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
# The page's own controls (--http-controls, its token) against a paced run, then a 100 000-step run: domain 107.
add_test(NAME web_browser_controls
  COMMAND ${PMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py --part controls --pma $<TARGET_FILE:pma>
          --work ${PROJECT_BINARY_DIR}/test_artifacts/web_browser_controls --domain 107
          --scenario ${PROJECT_SOURCE_DIR}/scenarios/03_pma_reference_1.yaml
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(web_browser_controls PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE)
