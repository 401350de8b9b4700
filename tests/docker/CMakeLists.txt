# docker/Dockerfile's recipe, checked without a container engine (tests/docker/check_image_recipe.sh):
# the setup script and build it runs, the runtime packages against the binaries' libraries, the
# non-root entrypoint, and the HEALTHCHECK command against the installed rstar-server (domain 229).
add_test(NAME docker_image_recipe
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_image_recipe.sh ${PROJECT_SOURCE_DIR}
    ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/image 229 "${RSTAR_SANITIZE}")
set_tests_properties(docker_image_recipe PROPERTIES
  TIMEOUT 300
  RUN_SERIAL TRUE
  ENVIRONMENT_MODIFICATION
    "CYCLONEDDS_URI=set:file://${PROJECT_SOURCE_DIR}/idl/cyclonedds-loopback.xml")
