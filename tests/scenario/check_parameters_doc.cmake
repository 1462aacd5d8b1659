# ctest parameters_doc_is_current: docs/parameters.md must be what `pma params --markdown` prints from the parameter
# tables. Arguments: -DPMA=<the pma program> -DDOC=<docs/parameters.md> -DOUT=<where to put the generated text>.
execute_process(COMMAND ${PMA} params --markdown OUTPUT_VARIABLE generated ERROR_VARIABLE errors RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${PMA} params --markdown failed (${rc}): ${errors}")
endif()
file(WRITE ${OUT} "${generated}")
set(regenerate "regenerate it from the repository root with:\n  ${PMA} params --markdown > docs/parameters.md")
if(NOT EXISTS ${DOC})
  message(FATAL_ERROR "${DOC} is missing; ${regenerate}")
endif()
file(READ ${DOC} committed)
if(NOT committed STREQUAL generated)
  message(FATAL_ERROR "${DOC} differs from what the parameter tables generate (see: diff -u ${DOC} ${OUT}); "
                      "${regenerate}")
endif()
message(STATUS "${DOC} is current")
