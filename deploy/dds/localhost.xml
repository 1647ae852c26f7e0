<?xml version="1.0" encoding="UTF-8" ?>
<!-- Foos default for one machine: UDP, with Fast DDS's multicast discovery, on every interface
     (the loopback interface has no multicast: with UDP on 127.0.0.1 alone and initial peers, a
     cluster of 7-8 processes did not discover itself).
     No shared memory: with Fast DDS 2.9.1's shared-memory transport, a service killed with
     SIGKILL and restarted (the launcher's restart: on-failure) often never heard its readers'
     topics again (referee killed every 14 s in one lockstep match: a restarted one stalled at
     the 3rd and at the 5th kill over shared memory, never in 10 kills over UDP).
     localhost-shm.xml adds shared memory for speed where no process is killed.
     Multicast discovery reaches the whole network segment: clusters on other hosts of the LAN
     with the same FOOS_DOMAIN (default 0) see each other; give each its own domain. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>foos_udp</transport_id>
        <type>UDPv4</type>
        <!-- 4 MiB socket buffers (bus::kSocketBufferBytes): with the OS default of 208 kB two
             640x480 camera frames (300 kB each) in one tick overflowed the receiver and waited
             for a resend; the kernel caps this at net.core.rmem_max / wmem_max. -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="foos_localhost" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>foos_udp</transport_id>
        </userTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
