<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile for every process of the graph (docs/architecture.md, "DDS"): the shared-memory segment is raised
     so a 640x360 (and a 1280x720) rgb8 image goes through shared memory instead of fragmented UDP; UDPv4 stays for
     discovery and for peers on other hosts. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>shm_large_segment</transport_id>
      <type>SHM</type>
      <segment_size>16777216</segment_size>
      <maxMessageSize>4194304</maxMessageSize>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>udp</transport_id>
      <type>UDPv4</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="landing_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>shm_large_segment</transport_id>
        <transport_id>udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
