# The container files (docker/): the compose file validates with docker-compose when it is installed (skipped
# otherwise), and the Dockerfile, the compose file, the smoke script and README "Deploy across machines" name only
# subcommands and options the built `pma` has; the checker must find the four mistakes planted in bad/.
find_program(PMA_PYTHON3 python3)
find_program(PMA_DOCKER_COMPOSE docker-compose)

foreach(file docker-compose docker-compose.hosts)
  if(PMA_DOCKER_COMPOSE)
    add_test(NAME docker_config_${file}
             COMMAND ${PMA_DOCKER_COMPOSE} -f ${PROJECT_SOURCE_DIR}/docker/${file}.yml --profile tools config -q)
  else()
    add_test(NAME docker_config_${file} COMMAND ${CMAKE_COMMAND} -E echo
             "docker-compose not installed (scripts/install-deps.sh --containers): skipped")
    set_tests_properties(docker_config_${file} PROPERTIES SKIP_REGULAR_EXPRESSION "skipped")
  endif()
  # The hosts file requires the server's address; the value is never contacted.
  set_tests_properties(docker_config_${file} PROPERTIES TIMEOUT 60 ENVIRONMENT "PMA_DISCOVERY=198.51.100.1:11811")
endforeach()

if(PMA_PYTHON3)
  set(check ${PMA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_pma_commands.py $<TARGET_FILE:pma>)
  add_test(NAME docker_pma_commands
           COMMAND ${check} docker/Dockerfile docker/Dockerfile.deb docker/docker-compose.hosts.yml
                   docker/docker-compose.yml scripts/container_smoke.sh --section "Deploy across machines" README.md docker/README.md
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  add_test(NAME docker_pma_commands_finds_planted_mistakes
           COMMAND ${check} tests/docker/bad/docker-compose.yml tests/docker/bad/smoke.sh
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(docker_pma_commands_finds_planted_mistakes PROPERTIES PASS_REGULAR_EXPRESSION
    "service plant\\)?: `pma plant` has no option '--domian'.*service disturb\\)?: `pma disturb` has no option '--pace'.*no subcommand 'simulat'.*run disturb\\)?: `pma disturb` has no option '--windows'.*4 unknown")
  set_tests_properties(docker_pma_commands docker_pma_commands_finds_planted_mistakes PROPERTIES TIMEOUT 60)
endif()
