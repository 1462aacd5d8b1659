# The transport library: what each topic kind's writers and readers get from the shipped QoS profiles, and a user's
# profile file that redefines one; the closed vocabularies of the topics (transport/messages.hpp), without DDS.
pma_add_test(transport_qos_test SOURCES qos_test.cpp DEPS pma::transport)
pma_add_test(messages_test SOURCES messages_test.cpp DEPS pma::transport)
# Which Fast DDS shared-memory files belong to no live process (transport/shm_reclaim.hpp), on files the test makes.
pma_add_test(shm_reclaim_test SOURCES shm_reclaim_test.cpp DEPS pma::transport)
# A reader callback that writes, in a participant that reads what it writes, never deadlocks (no intra-process delivery).
pma_add_test(callback_write_test SOURCES callback_write_test.cpp DEPS pma::transport)
# The shipped Fast DDS profiles (profiles/*.xml) as Fast DDS reads them, and ROS_DISCOVERY_SERVER clients that meet
# only through a `fastdds discovery` server on 127.0.0.1.
pma_add_test(transport_profiles_test SOURCES profiles_test.cpp DEPS pma::transport pma::process)
# The runs a service says it serves on pma/health (ParticipantHealth.serves), without DDS.
pma_add_test(serves_test SOURCES serves_test.cpp DEPS pma::transport)
