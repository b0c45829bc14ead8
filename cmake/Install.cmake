# The installed package (docs/embedding.md): `cmake --install build/release --prefix P` puts the libraries,
# their public headers, the `swarmgrid` binary and a CMake package in P, and `cpack -G DEB` makes a Debian
# package of the same. A consumer's find_package(swarmgrid 0.2 REQUIRED [COMPONENTS baselines approaches])
# gets swarmgrid::lockgrid, swarmgrid::cep, swarmgrid::agents and swarmgrid::runtime (needing oneTBB,
# nlohmann-json and the ConcurrentQueue headers), and with the components swarmgrid::baselines and
# swarmgrid::approaches (needing Eigen and OMPL as well).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(SWARMGRID_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/swarmgrid)

set(core lockgrid cep agents runtime)
set(extra baselines approaches)
foreach(part IN LISTS core extra)
  set_target_properties(swarmgrid_${part} PROPERTIES EXPORT_NAME ${part})
  target_include_directories(swarmgrid_${part} PUBLIC $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${part}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/runtime/generated/include/swarmgrid/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/swarmgrid)
# The warning flags are private to every target; a static library's private links are exported as link
# dependencies only (nothing of them reaches a consumer's compile), so the flag target is exported too.
set_target_properties(swarmgrid_warnings PROPERTIES EXPORT_NAME warnings)
install(TARGETS swarmgrid_warnings swarmgrid_lockgrid swarmgrid_cep swarmgrid_agents swarmgrid_runtime EXPORT swarmgridTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS swarmgrid_baselines swarmgrid_approaches EXPORT swarmgridExtraTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS swarmgrid RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT swarmgridTargets NAMESPACE swarmgrid:: DESTINATION ${SWARMGRID_CMAKE_DIR})
install(EXPORT swarmgridExtraTargets NAMESPACE swarmgrid:: DESTINATION ${SWARMGRID_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/swarmgridConfig.cmake.in ${PROJECT_BINARY_DIR}/swarmgridConfig.cmake
                              INSTALL_DESTINATION ${SWARMGRID_CMAKE_DIR})
# 0.x: a minor version may change the API (CHANGELOG.md), so a consumer asking for 0.2 accepts 0.2.*.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/swarmgridConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/swarmgridConfig.cmake ${PROJECT_BINARY_DIR}/swarmgridConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/swarmgridImports.cmake
        DESTINATION ${SWARMGRID_CMAKE_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# cpack -G DEB (run in the build directory): the install as a Debian package, depending on the Debian
# packages of what the binary and the libraries' consumers need.
set(CPACK_PACKAGE_NAME swarmgrid)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "swarmgrid developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "lock-free concurrent runtime for online collision-free paths of UAV swarms")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libtbb12, libompl16, libstdc++6, libtbb-dev, libconcurrentqueue-dev, nlohmann-json3-dev")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "libeigen3-dev, libompl-dev")
include(CPack)
