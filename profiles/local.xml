<?xml version="1.0" encoding="UTF-8"?>
<!--
  local.xml: every participant on one machine (or in containers that share /dev/shm and the network namespace).
  Data over shared memory, with UDP beside it for what shared memory cannot carry; discovery by multicast on every
  interface, as Fast DDS does by default. Use it as the starting point of a deployment's own file.

    pma run --dds-profile profiles/local.xml
    FASTRTPS_DEFAULT_PROFILES_FILE=profiles/local.xml pma plant

  The endpoint QoS keep the program's built-in profiles (docs/dds.md, "QoS"): a <data_writer> or <data_reader>
  named pma_stream_writer, pma_queue_reader, ... added here would replace them.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pma_local_shm</transport_id>
        <type>SHM</type>
        <segment_size>2097152</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>pma_local_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="pma_local" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>pma_local_shm</transport_id>
          <transport_id>pma_local_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
