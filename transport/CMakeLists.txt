# Adapter: the one DDS library. Participant, typed readers and writers, QoS, transports, health. Only this library
# and the generated types (idl/) include Fast DDS headers.
pma_add_library(transport SOURCES dds_node.cpp messages.cpp health.cpp run_session.cpp
  DEPS pma::idl pma::runtime fastrtps fastcdr Eigen3::Eigen)
