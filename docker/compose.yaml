# tlqr on one internal network: the planning service (with its replanning monitor) and two
# clients that each track a plan on a simulated noisy robot and follow the replans.
#
#   docker compose -f docker/compose.yaml up --build        (Compose v2)
#   docker-compose -f docker/compose.yaml up --build        (Debian's docker-compose 1.29)
#
# The network is internal (no route out, no address on the host's side of the bridge) with a
# fixed subnet, ${TLQR_NET}.0/24; the containers have fixed addresses and Cyclone DDS uses them
# as explicit peers, with multicast off (cyclonedds-compose.xml). Configs are mounted read-only.
# Variables (all optional): TLQR_IMAGE, TLQR_BASE (build base), TLQR_NET (first three octets),
# TLQR_EPS (noise), TLQR_STEP_MS (wall time per simulated step), TLQR_LOG_LEVEL (server),
# TLQR_TRACES (a host folder for the traces, writable by uid 10001; default a named volume).
x-tlqr: &tlqr
  image: ${TLQR_IMAGE:-tlqr:latest}
  build:
    context: ..
    dockerfile: docker/Dockerfile
    args:
      BASE: ${TLQR_BASE:-debian:bookworm-slim}
  environment:
    CYCLONEDDS_URI: file:///etc/tlqr/cyclonedds.xml
    TLQR_NET: ${TLQR_NET:-10.93.17}
  init: true
  read_only: true
  tmpfs:
    - /tmp

services:
  server:
    <<: *tlqr
    command: ["tlqr_server", "--log-level", "${TLQR_LOG_LEVEL:-info}"]
    volumes:
      - ./cyclonedds-compose.xml:/etc/tlqr/cyclonedds.xml:ro
    networks:
      tlqr:
        ipv4_address: ${TLQR_NET:-10.93.17}.10

  client1:
    <<: *tlqr
    # a push at step 3 (0.3 m in x and y) makes sure the monitor replans for this one
    command: ["tlqr_client", "run", "/etc/tlqr/request.json", "--client-id", "client1",
              "--eps", "${TLQR_EPS:-0.1}", "--seed", "1", "--step-ms", "${TLQR_STEP_MS:-500}",
              "--disturb-step", "3", "--disturb", "0.3,0.3,0",
              "--trace", "/var/lib/tlqr/traces/client1.json"]
    depends_on:
      server:
        condition: service_healthy
    healthcheck:
      disable: true
    volumes:
      - ./cyclonedds-compose.xml:/etc/tlqr/cyclonedds.xml:ro
      - ./request.json:/etc/tlqr/request.json:ro
      - ${TLQR_TRACES:-traces}:/var/lib/tlqr/traces
    networks:
      tlqr:
        ipv4_address: ${TLQR_NET:-10.93.17}.21

  client2:
    <<: *tlqr
    command: ["tlqr_client", "run", "/etc/tlqr/request.json", "--client-id", "client2",
              "--eps", "${TLQR_EPS:-0.1}", "--seed", "2", "--step-ms", "${TLQR_STEP_MS:-500}",
              "--trace", "/var/lib/tlqr/traces/client2.json"]
    depends_on:
      server:
        condition: service_healthy
    healthcheck:
      disable: true
    volumes:
      - ./cyclonedds-compose.xml:/etc/tlqr/cyclonedds.xml:ro
      - ./request.json:/etc/tlqr/request.json:ro
      - ${TLQR_TRACES:-traces}:/var/lib/tlqr/traces
    networks:
      tlqr:
        ipv4_address: ${TLQR_NET:-10.93.17}.22

networks:
  tlqr:
    internal: true
    driver: bridge
    driver_opts:
      # no IPv4 address on the host's side: containers reach only each other
      com.docker.network.bridge.inhibit_ipv4: "true"
    ipam:
      config:
        - subnet: ${TLQR_NET:-10.93.17}.0/24

volumes:
  traces:
