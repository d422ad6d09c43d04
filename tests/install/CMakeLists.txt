# Install, link, package: the install tree works for another project, and the .deb is sound.
find_program(SH sh REQUIRED)
add_test(NAME install.consumer_builds_against_install
         COMMAND ${SH} ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/consumer)
find_program(DPKG_DEB dpkg-deb)
if(DPKG_DEB)
  add_test(NAME install.deb_control_files_and_version
           COMMAND ${SH} ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/deb)
  set_tests_properties(install.deb_control_files_and_version PROPERTIES TIMEOUT 600)
endif()
set_tests_properties(install.consumer_builds_against_install PROPERTIES TIMEOUT 600)
