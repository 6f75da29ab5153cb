<?xml version="1.0" encoding="UTF-8"?>
<!-- worm_common's Fast DDS profile (worm_common/fastdds.py says when it applies): a new
     participant announces itself every 0.1 s for its first 5 s, then every 1 s (Fast DDS:
     5 times in 0.5 s, then every 3 s). Nothing else differs from Fast DDS's defaults. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="worm_discovery" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>50</count>
              <period><sec>0</sec><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
            <leaseAnnouncement><sec>1</sec><nanosec>0</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
