# `cmake --install build --prefix P` and `cpack -G DEB` (docs/install.md): a relocatable tree
#   P/bin/groundwork (the front), groundwork-headless, groundwork-gui, groundwork-bench-peers
#   P/share/groundwork/{prompts,samples,robots,settings,paper}
#   P/share/applications/groundwork.desktop, P/share/icons/hicolor/scalable/apps/groundwork.svg
#   P/share/man/man1/groundwork.1, P/share/doc/groundwork/
# The executables find everything from /proc/self/exe (app/commands/locations.h,
# pipeline/prompts/prompt_library.cpp): no path of the build machine is used once installed. They
# link Groundwork's own code statically, so they need no RPATH; the build tree's RPATH (Debian's
# openmpi folder, which VTK's MPI module adds) is dropped on install.
include(GNUInstallDirs)
set(GW_INSTALL_DATA "${CMAKE_INSTALL_DATADIR}/groundwork")

install(TARGETS groundwork groundwork-headless groundwork-gui groundwork-bench-peers RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The modules the executables load on first use (pipeline/core/modules.h): images of formats other
# than PNG (core/image_codecs.h), ROS 1 bags (recordings/bag_module.h), ONNX networks
# (segmentation/dnn_module.h), HTTP (models/curl_module.h); found as ../lib/groundwork from bin/.
install(TARGETS gw_image_codecs gw_rosbag gw_dnn gw_curl LIBRARY DESTINATION lib/groundwork)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/prompts/ DESTINATION ${GW_INSTALL_DATA}/prompts
        FILES_MATCHING PATTERN "*.prompt" PATTERN "*.schema.json" PATTERN "README.md")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/robots/ DESTINATION ${GW_INSTALL_DATA}/robots)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/settings/ DESTINATION ${GW_INSTALL_DATA}/settings)
# The samples, with the frames they name under ../shared/data copied into samples/data/ and their
# paths rewritten to point there (cmake/install_samples.cmake).
install(CODE "set(GW_SAMPLES_SOURCE \"${PROJECT_SOURCE_DIR}/resources/samples\")
              set(GW_SHARED_DATA \"${GW_DATA_DIR}\")
              set(GW_SAMPLES_DESTINATION \"${GW_INSTALL_DATA}/samples\")")
install(SCRIPT ${PROJECT_SOURCE_DIR}/cmake/install_samples.cmake)
# The paper's reported figures, which `groundwork eval` compares its table with.
set(GW_PAPER_TABLE "${PROJECT_SOURCE_DIR}/../shared/paper/table.json")
if(EXISTS ${GW_PAPER_TABLE})
  install(FILES ${GW_PAPER_TABLE} DESTINATION ${GW_INSTALL_DATA}/paper)
endif()

install(FILES ${PROJECT_SOURCE_DIR}/resources/groundwork.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES ${PROJECT_SOURCE_DIR}/resources/icons/app.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps
        RENAME groundwork.svg)
install(FILES ${PROJECT_SOURCE_DIR}/resources/man/groundwork.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/SECURITY.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/groundwork)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/groundwork FILES_MATCHING PATTERN "*.md")

# cpack -G DEB in the build folder: groundwork_<version>_<arch>.deb, installed under /usr, its
# Depends computed by dpkg-shlibdeps from the three executables (dpkg-dev, scripts/install-deps.sh).
set(CPACK_PACKAGE_NAME groundwork)
set(CPACK_PACKAGE_VENDOR "Groundwork")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Robot task-planning workbench with 3D-grounded vision-language models")
set(CPACK_PACKAGE_DESCRIPTION
    "Groundwork perceives a work cell (organized point clouds, RGB-D, LiDAR, ROS bags), asks a
vision-language model for a manipulation plan, checks it with a deterministic verifier (collisions,
grasps, placements), records the operator's signed approval and runs it on a simulated or ROS arm.
Headless command-line tools and a Qt workbench.")
set(CPACK_PACKAGE_CONTACT "Groundwork maintainers <groundwork@localhost>")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CPACK_PACKAGE_CONTACT}")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_GENERATOR DEB)
set(CPACK_STRIP_FILES ON)  # the line tables stay in the build tree
include(CPack)
