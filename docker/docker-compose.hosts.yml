# The pma services spread over several hosts, one discovery server for all (README.md "Deploy across machines").
# Each host runs the services it should with the same images:
#   PMA_DISCOVERY=10.0.0.5:11811 docker-compose -f docker-compose.hosts.yml up -d discovery plant controller monitor
#   PMA_DISCOVERY=10.0.0.5:11811 docker-compose -f docker-compose.hosts.yml up -d --scale worker=4 worker
#
# The containers share their host's network (network_mode: host), so that each participant announces an address
# the other hosts reach; data over UDP only (profiles/udp_only.xml: each container still has its own /dev/shm).
# Settings:
#   PMA_DISCOVERY         the server, IP:PORT of its host (required on every host)
#   PMA_DISCOVERY_LISTEN  the discovery service's listening address (default 0.0.0.0: every interface)
#   PMA_DISCOVERY_PORT    its port (default 11811)
#   PMA_DDS_PROFILE_NAME  the participant profile of udp_only.xml (default pma_udp_only; pma_udp_loopback keeps
#                         everything on 127.0.0.1, for a try on one machine)
#   PMA_IMAGE, PMA_DOMAIN, PMA_CAMPAIGN   as in docker-compose.yml

x-pma: &pma
  image: ${PMA_IMAGE:-localhost/pma:latest}
  environment:
    ROS_DISCOVERY_SERVER: ${PMA_DISCOVERY:?set PMA_DISCOVERY to IP:PORT of the discovery server's host}
    PMA_DDS_PROFILE_NAME: ${PMA_DDS_PROFILE_NAME:-pma_udp_only}
  network_mode: host
  stop_grace_period: 5s
  restart: on-failure

services:
  discovery:
    image: ${PMA_IMAGE:-localhost/pma:latest}
    entrypoint: ["fastdds"]
    command: ["discovery", "-i", "0", "-l", "${PMA_DISCOVERY_LISTEN:-0.0.0.0}", "-p", "${PMA_DISCOVERY_PORT:-11811}"]
    init: true
    network_mode: host
    stop_grace_period: 5s
    restart: on-failure

  plant:
    <<: *pma
    command: ["plant", "--domain", "${PMA_DOMAIN:-0}"]

  controller:
    <<: *pma
    command: ["controller", "--domain", "${PMA_DOMAIN:-0}"]

  monitor:
    <<: *pma
    command: ["monitor", "--domain", "${PMA_DOMAIN:-0}", "--out", "/data/out"]
    volumes: ["monitor-out:/data/out"]

  worker:
    <<: *pma
    command: ["worker", "--domain", "${PMA_DOMAIN:-0}", "--log-dir", "/data/workers"]

  optimizer:
    <<: *pma
    command: ["optimize", "${PMA_CAMPAIGN:-/usr/share/pma/scenarios/campaigns/dds_check.yaml}", "--workers", "0",
              "--worker-wait", "300", "--domain", "${PMA_DOMAIN:-0}", "--out", "/data/campaign"]
    volumes: ["campaign:/data/campaign"]
    restart: "no"

  start:
    <<: *pma
    entrypoint: ["pma", "start", "--domain", "${PMA_DOMAIN:-0}"]
    command: ["/usr/share/pma/scenarios/03_pma_reference_1.yaml"]
    profiles: [tools]
    restart: "no"

  disturb:
    <<: *pma
    entrypoint: ["pma", "disturb", "--domain", "${PMA_DOMAIN:-0}"]
    command: ["--help"]
    profiles: [tools]
    restart: "no"

volumes:
  monitor-out:
  campaign:
