# The pma services on one host (docker-compose 1.29 or `docker compose`; podman through `podman system service`).
# From docker/:  docker-compose up -d --scale worker=2     (docker/README.md; README.md "Deploy across machines")
#
# Every container has a /dev/shm and a network namespace of its own, so the participants talk UDP only
# (profiles/udp_only.xml, the image's FASTRTPS_DEFAULT_PROFILES_FILE) and find each other through one Fast DDS
# discovery server (ROS_DISCOVERY_SERVER) instead of multicast. The server has a fixed address on the stack's
# network because container names are not resolvable on every engine; every other service depends on it, so it is
# created first and no other container takes its address. Settings (all optional):
#   PMA_IMAGE      image of every service                 (default localhost/pma:latest)
#   PMA_DOMAIN     DDS domain id                          (default 0)
#   PMA_SUBNET     the stack's /24 network, its first     (default 172.30.85: 172.30.85.0/24, the server on
#                  three numbers                            172.30.85.2)
#   PMA_DISCOVERY  the server list of every participant   (default 172.30.85.2:11811: set it with PMA_SUBNET)
#   PMA_CAMPAIGN   the optimizer's campaign file          (default the shipped dds_check.yaml)

x-pma: &pma
  image: ${PMA_IMAGE:-localhost/pma:latest}
  environment:
    ROS_DISCOVERY_SERVER: ${PMA_DISCOVERY:-172.30.85.2:11811}
  networks: [pma]
  depends_on: [discovery]
  # Every participant leaves within 2 s of SIGTERM, also as PID 1 (docs/dds.md, "The run protocol"); the margin
  # is for a loaded host, where the monitor may still be writing a record when the signal comes.
  stop_grace_period: 5s
  restart: on-failure

services:
  discovery:
    image: ${PMA_IMAGE:-localhost/pma:latest}
    entrypoint: ["fastdds"]
    command: ["discovery", "-i", "0", "-l", "${PMA_SUBNET:-172.30.85}.2", "-p", "11811"]
    # fastdds has no SIGTERM handler, and the kernel does not end a PID 1 by a signal it does not handle.
    init: true
    networks:
      pma:
        ipv4_address: ${PMA_SUBNET:-172.30.85}.2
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
    # The default name, <container id>-<16 random hexadecimal digits>, is unique however many are scaled.
    command: ["worker", "--domain", "${PMA_DOMAIN:-0}", "--log-dir", "/data/workers"]

  optimizer:
    <<: *pma
    # One campaign per volume over the stack's workers; it exits when the campaign is done (restart: no). Started
    # again on the same volume it refuses (the database exists): `docker-compose run --rm optimizer optimize
    # --resume /data/campaign/<name>_campaign` continues it, `docker-compose down -v` starts over.
    command: ["optimize", "${PMA_CAMPAIGN:-/usr/share/pma/scenarios/campaigns/dds_check.yaml}", "--workers", "0",
              "--worker-wait", "300", "--domain", "${PMA_DOMAIN:-0}", "--out", "/data/campaign"]
    volumes: ["campaign:/data/campaign"]
    restart: "no"

  # Tools, run on demand (`docker-compose run --rm start`, `docker-compose run --rm disturb --run ID ...`): their
  # arguments follow the subcommand.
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

networks:
  pma:
    ipam:
      # podman reports its IPAM driver as this option, and docker-compose 1.29 refuses to reuse a network (as every
      # `docker-compose run` does) whose IPAM options differ from the file's; Docker's default driver ignores it.
      options:
        driver: host-local
      config:
        - subnet: ${PMA_SUBNET:-172.30.85}.0/24

volumes:
  monitor-out:
  campaign:
