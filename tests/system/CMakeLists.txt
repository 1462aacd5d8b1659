# Multi-process end-to-end tests: each test uses its own DDS domain id, shared memory only (no network), bounded
# waits, and stops only the processes it started, by PID.
pma_add_test(system_test SERIAL
  SOURCES lockstep_test.cpp runtime_test.cpp monitor_test.cpp run_lifecycle_test.cpp campaign_test.cpp worker_pool_test.cpp
    latency_test.cpp supervision_test.cpp safety_test.cpp fault_matrix_test.cpp bad_input_test.cpp
    realtime_scheduling_test.cpp start_test.cpp self_contained_start_test.cpp
  DEPS pma::process pma::optimizer_output pma::optimizer_node pma::transport pma::scenario pma::controller pma::episode
       nlohmann_json::nlohmann_json)
target_compile_definitions(system_test PRIVATE PMA_BINARY="$<TARGET_FILE:pma>")
add_dependencies(system_test pma)
# The DDS side of the run protocol (transport/run_session) in one process, against a fake plant: no child processes.
pma_add_test(run_session_test SOURCES run_session_test.cpp DEPS pma::transport)
# Long-lived services that keep hearing a controller killed with SIGKILL and restarted, under CPU load.
pma_add_test(restart_test SERIAL
  SOURCES restart_test.cpp
  DEPS pma::process pma::transport pma::scenario pma::controller pma::episode)
target_compile_definitions(restart_test PRIVATE PMA_BINARY="$<TARGET_FILE:pma>")
add_dependencies(restart_test pma)
# Deployment: every participant leaves within 2 s of SIGTERM whatever it waits for; worker identities that do not
# collide; Fast DDS XML profiles (profiles/, --dds-profile, FASTRTPS_DEFAULT_PROFILES_FILE) and a discovery server
# (ROS_DISCOVERY_SERVER, `fast-discovery-server` on 127.0.0.1) under lockstep runs; bad profiles are exit status 2;
# a worker holding requests leaves within 2 s of SIGTERM, and `pma optimize --dds-profile` reaches its workers.
pma_add_test(deployment_test SERIAL
  SOURCES bounded_wait_test.cpp worker_identity_test.cpp profiles_test.cpp worker_exit_test.cpp
  DEPS pma::process pma::optimizer_output pma::transport pma::scenario nlohmann_json::nlohmann_json)
target_compile_definitions(deployment_test PRIVATE PMA_BINARY="$<TARGET_FILE:pma>")
add_dependencies(deployment_test pma)
# Across hosts: participants in network namespaces on a bridge that floods no multicast, UDP only, meeting through
# discovery servers (one of two killed mid-run) or initial peers; lockstep runs bit-identical to `pma simulate`, a
# runtime disturbance, a campaign over remote workers, bounded waits. Skipped without root or `ip netns`.
pma_add_test(multihost_test SERIAL
  SOURCES multihost_test.cpp
  DEPS pma::process pma::optimizer_output nlohmann_json::nlohmann_json)
target_compile_definitions(multihost_test PRIVATE PMA_BINARY="$<TARGET_FILE:pma>")
add_dependencies(multihost_test pma)
