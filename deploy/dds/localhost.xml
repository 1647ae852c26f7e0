<?xml version="1.0" encoding="UTF-8" ?>
<!-- Foos default: every participant on this machine only. Shared memory carries the data;
     UDP on the loopback interface carries discovery (and data when shared memory is not
     shared, e.g. between containers without ipc: host). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>foos_shm</transport_id>
        <type>SHM</type>
        <!-- Room for camera frames (a 640x480 grey frame is 300 kB, 1280x720 BGR 2.7 MB) with
             a few in flight; the default 512 kB segment holds one grey frame. -->
        <segment_size>33554432</segment_size>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>foos_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="foos_localhost" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>foos_shm</transport_id>
          <transport_id>foos_loopback</transport_id>
        </userTransports>
        <builtin>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
