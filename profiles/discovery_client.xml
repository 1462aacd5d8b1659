<?xml version="1.0" encoding="UTF-8"?>
<!--
  discovery_client.xml: discovery through a Fast DDS discovery server, for networks where multicast does not pass
  (most clouds, container networks, many lab VLANs). Start the server first, on a host every participant reaches:

    fastdds discovery -i 0 -l 10.0.0.5 -p 11811

  then every participant with this file, its server address edited below:

    pma run --dds-profile profiles/discovery_client.xml

  ROS_DISCOVERY_SERVER (IP:PORT;IP:PORT..., a position being the server id of `fastdds discovery -i`), when set,
  replaces the server list below, so one file serves every deployment. Data over UDP only (containers with a
  /dev/shm of their own); participants find each other through the server and then talk directly.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pma_client_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="pma_discovery_client" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>pma_client_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <!-- The prefix of `fastdds discovery -i 0`: 44.53.<id in hex>.5f.45.50.52.4f.53.49.4d.41 -->
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator>
                    <udpv4>
                      <address>127.0.0.1</address>
                      <port>11811</port>
                    </udpv4>
                  </locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <clientAnnouncementPeriod>
              <sec>0</sec>
              <nanosec>250000000</nanosec>
            </clientAnnouncementPeriod>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
