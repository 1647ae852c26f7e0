<?xml version="1.0" encoding="UTF-8" ?>
<!-- One machine: shared memory between processes as well as UDP (with multicast discovery),
     with a shared-memory segment large enough for camera frames, which it carries 2-3x faster
     (p99 about 1 ms instead of 20 ms; deploy/README.md). Not the default: with Fast DDS 2.9.1,
     a process killed with SIGKILL and restarted often never receives its topics again (see
     localhost.xml). -->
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
        <transport_id>foos_udp_beside_shm</transport_id>
        <type>UDPv4</type>
        <!-- 4 MiB socket buffers (bus::kSocketBufferBytes): with the OS default of 208 kB two
             640x480 camera frames (300 kB each) in one tick overflowed the receiver and waited
             for a resend; the kernel caps this at net.core.rmem_max / wmem_max. -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="foos_localhost_shm" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>foos_shm</transport_id>
          <transport_id>foos_udp_beside_shm</transport_id>
        </userTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
