<?xml version="1.0" encoding="UTF-8"?>
<!--
  initial_peers.xml: discovery without multicast and without a server. Every participant announces itself to the
  listed peers only (unicast); list the address of every host that runs a participant, this one included. As
  shipped, an example for one machine on 127.0.0.1 (no traffic on any other interface). For several hosts: a
  <locator> per host in initialPeersList, this host's own address in metatrafficUnicastLocatorList, and the
  interfaceWhiteList removed (or set to this host's address).

    pma run --dds-profile profiles/initial_peers.xml

  A peer's port is left out: Fast DDS then tries the well-known unicast discovery ports of the domain for the
  first participants of each host (participant ids 0 to maxInitialPeersRange-1; raised to 32 here, as a
  `pma run` starts several participants per host). Data over UDP only. Multicast is off: a participant whose
  metatrafficUnicastLocatorList is set gets no default multicast locator, so it neither listens on nor announces one.
  Announcements as the program's own discovery (docs/dds.md, "Transports"): 10 at start 50 ms apart, then one a
  second. With Fast DDS's default of one every 3 s a newcomer often heard a peer only after `pma start`'s 2 s window
  (docs/dds.md, "Across hosts").
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>pma_peers_udp</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="pma_initial_peers" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>pma_peers_udp</transport_id>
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
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
