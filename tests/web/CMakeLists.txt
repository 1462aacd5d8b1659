pma_add_test(web_test SOURCES live_runs_test.cpp web_server_test.cpp
  DEPS pma::web pma::metrics pma::optimizer_output PkgConfig::HTTPLIB)

# The page in headless Chromium (Debian's chromium, chromium-driver, python3-selenium), one part of browser_test.py a
# test, each on a DDS domain of its own. Debian's Python: a python3 first on PATH (pyenv) may lack selenium.
find_program(PMA_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
function(pma_browser_test name part domain)
  add_test(NAME ${name}
    COMMAND ${PMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py --part ${part} --pma $<TARGET_FILE:pma>
            --work ${PROJECT_BINARY_DIR}/test_artifacts/${name} --domain ${domain}
            --scenario ${PROJECT_SOURCE_DIR}/scenarios/03_pma_reference_1.yaml
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE)
endfunction()
# A paced run watched live: table, plots, a CLI disturbance and gains change, the stored run: domain 104.
pma_browser_test(web_browser run 104)
# The campaign view: `pma optimize CAMPAIGN --http`, then the stored campaign through `pma monitor --http`: domain 105.
pma_browser_test(web_browser_campaign campaign 105)
# The page's own controls (--http-controls, its token) against a paced run, then a 100 000-step run: domain 100.
pma_browser_test(web_browser_controls controls 100)
