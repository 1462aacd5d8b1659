<?xml version="1.0" encoding="UTF-8"?>
<!--
  The QoS of the project's topic kinds (docs/dds.md, "QoS"; transport/topics.hpp says each topic's kind): one
  data_writer and one data_reader profile per kind, pma_<kind>_writer and pma_<kind>_reader. Compiled into the
  transport library at build time; a deployment redefines a profile by name in the file that
  FASTRTPS_DEFAULT_PROFILES_FILE names (its definition replaces this one whole).

  Every kind: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST with a depth per instance (a run, or a participant for health),
  at most 256 instances a writer (max_samples = 256 x depth), 16 samples allocated up front. Liveliness: a 2 s
  lease, MANUAL_BY_TOPIC, each writer asserted by its participant every 0.5 s (a quarter of the lease), so that a
  reader learns within 2 s that a writer's process died or stalls (Fast DDS 2.9.1 keeps an AUTOMATIC writer of a
  dead process alive while another one is; a reader tracks its writers by its own kind, so both sides are manual). The stream kind also has
  a 1 s deadline per instance: a reader learns that a live run fell silent. Writers: dynamic
  reusable history memory (a large bounded type costs only what a sample holds), a heartbeat every 5 ms (the
  default 3 s stalls a reliable writer after a loss). Readers: preallocated-with-realloc memory, the one pool of
  Fast DDS 2.9.1 that stores an unregister (a change without payload), and a heartbeat acknowledged at once (an
  unregister waits for every reader's acknowledgment).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <!-- stream: a run's per-step samples (state, reference, command), 4096 per run: a reader that matches late
         still gets the run from its start. -->
    <data_writer profile_name="pma_stream_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>4096</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1048576</max_samples>
          <max_instances>256</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
        </liveliness>
        <deadline>
          <period>
            <sec>1</sec>
            <nanosec>0</nanosec>
          </period>
        </deadline>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="pma_stream_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>4096</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1048576</max_samples>
          <max_instances>256</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
        </liveliness>
        <deadline>
          <period>
            <sec>1</sec>
            <nanosec>0</nanosec>
          </period>
        </deadline>
      </qos>
      <times>
        <heartbeatResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </heartbeatResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- queue: a run's requests (injections, gains, evaluation requests and results), 32 per run: every request
         of a run reaches a late joiner. -->
    <data_writer profile_name="pma_queue_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>256</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
        </liveliness>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="pma_queue_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>32</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>8192</max_samples>
          <max_instances>256</max_instances>
          <max_samples_per_instance>32</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
        </liveliness>
      </qos>
      <times>
        <heartbeatResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </heartbeatResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- latest: the current state only (episode control, summary, acks, health, study, worker status), 1 per
         instance in a writer: a late joiner never replays a START that a STOP replaced. -->
    <data_writer profile_name="pma_latest_writer">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>256</max_samples>
          <max_instances>256</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
        </liveliness>
      </qos>
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </heartbeatPeriod>
      </times>
      <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
    </data_writer>

    <!-- A latest reader keeps 4: a sample and the unregister that ends its instance can reach the reader before
         its callback takes them, and with 1 the unregister would replace the sample unread. -->
    <data_reader profile_name="pma_latest_reader">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>4</depth>
        </historyQos>
        <resourceLimitsQos>
          <max_samples>1024</max_samples>
          <max_instances>256</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>16</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <liveliness>
          <kind>MANUAL_BY_TOPIC</kind>
          <lease_duration>
            <sec>2</sec>
            <nanosec>0</nanosec>
          </lease_duration>
        </liveliness>
      </qos>
      <times>
        <heartbeatResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </heartbeatResponseDelay>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>
