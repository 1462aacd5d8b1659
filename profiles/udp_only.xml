<?xml version="1.0" encoding="UTF-8"?>
<!--
  udp_only.xml: UDP only, no shared memory. For containers with a /dev/shm of their own each (Fast DDS's default
  transports then match over UDP and carry no data over shared memory), or for hosts whose /dev/shm is small.
  Discovery by multicast, as Fast DDS does by default; where multicast does not pass, use discovery_client.xml
  or initial_peers.xml, or set ROS_DISCOVERY_SERVER beside this file.

    pma run --dds-profile profiles/udp_only.xml
    FASTRTPS_DEFAULT_PROFILES_FILE=/etc/pma/udp_only.xml pma controller

  Announcements as the program's own discovery (docs/dds.md, "Transports"): 10 at start 50 ms apart, then one a
  second; with Fast DDS's default of one every 3 s a newcomer sometimes heard a peer only after `pma start`'s 2 s
  window (docs/dds.md, "Across hosts").

  Profile pma_udp_loopback keeps every participant on 127.0.0.1 (this machine only, no traffic on any other
  interface): pma run --dds-profile pma_udp_loopback@profiles/udp_only.xml
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pma_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>pma_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="pma_udp_only" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>pma_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <leaseDuration><sec>10</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
            <initialAnnouncements>
              <count>10</count>
              <period><sec>0</sec><nanosec>50000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
    <participant profile_name="pma_udp_loopback">
      <rtps>
        <userTransports>
          <transport_id>pma_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
