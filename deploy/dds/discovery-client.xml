<?xml version="1.0" encoding="UTF-8" ?>
<!-- Discovery through a server instead of multicast, for many hosts or networks that drop
     multicast. Start the server once:  fastdds discovery -i 0 -l 192.0.2.10 -p 11811
     and point every process here (edit the server address). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- UDP only, as localhost.xml (no shared memory between the processes of one host). -->
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>foos_udp_discovery_client</transport_id>
        <type>UDPv4</type>
        <!-- 4 MiB socket buffers (bus::kSocketBufferBytes): with the OS default of 208 kB two
             640x480 camera frames (300 kB each) in one tick overflowed the receiver and waited
             for a resend; the kernel caps this at net.core.rmem_max / wmem_max. -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="foos_discovery_client" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>foos_udp_discovery_client</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>192.0.2.10</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
