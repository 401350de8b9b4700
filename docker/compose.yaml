# A server and a load-test client on one network.
#   docker compose -f docker/compose.yaml up --build
services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: rstar:latest
    command: ["--workers", "0", "--log-level", "info"]
    deploy:
      resources:
        limits:
          cpus: "2"
    networks: [rstar]
  load:
    image: rstar:latest
    depends_on:
      server:
        condition: service_healthy
    entrypoint: ["rstar-client"]
    command: ["load", "--testbed", "rect", "--map-ref", "--concurrency", "8", "--duration", "30", "--warmup", "2"]
    networks: [rstar]
networks:
  rstar: {}
