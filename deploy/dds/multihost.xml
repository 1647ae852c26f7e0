<?xml version="1.0" encoding="UTF-8" ?>
<!-- Several hosts without multicast (a real table: the vision PC, the motor PC, a learner):
     every participant is told its peers' addresses. Edit the addresses, then start each
     process with FASTDDS_DEFAULT_PROFILES_FILE pointing here. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- UDP only, as localhost.xml (no shared memory between the processes of one host). -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>foos_udp_multihost</transport_id>
        <type>UDPv4</type>
        <!-- 4 MiB socket buffers (bus::kSocketBufferBytes): with the OS default of 208 kB two
             640x480 camera frames (300 kB each) in one tick overflowed the receiver and waited
             for a resend; the kernel caps this at net.core.rmem_max / wmem_max. -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <!-- Each initial peer is announced to the ports of this many participants of that host
             (Fast DDS's default, 4, left a fifth process of one host, e.g. a table PC's
             players, unseen by unicast: a secured match with two more participants on the
             host never started). -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="foos_multihost" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>foos_udp_multihost</transport_id>
        </userTransports>
        <builtin>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
            <locator><udpv4><address>192.0.2.10</address></udpv4></locator>  <!-- table PC -->
            <locator><udpv4><address>192.0.2.11</address></udpv4></locator>  <!-- learner PC -->
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
