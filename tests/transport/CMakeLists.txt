# The transport library's QoS: what each topic kind's writers and readers get from the shipped profiles, and a
# user's profile file that redefines one.
pma_add_test(transport_qos_test SOURCES qos_test.cpp DEPS pma::transport)
