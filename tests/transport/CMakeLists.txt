# The closed vocabularies of the topics (transport/messages.hpp), without DDS.
pma_add_test(messages_test SOURCES messages_test.cpp DEPS pma::transport)
