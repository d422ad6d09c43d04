# The bash completion and the man page of wncs, generated from the built program's own help texts
# (scripts/gen-completion.sh, scripts/gen-manpage.sh with help2man), built with `all` and installed.
if(NOT TARGET wncs)
  return()
endif()
set(wncs_share ${PROJECT_BINARY_DIR}/share)
add_custom_command(OUTPUT ${wncs_share}/wncs.bash
  COMMAND ${CMAKE_COMMAND} -E make_directory ${wncs_share}
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/gen-completion.sh $<TARGET_FILE:wncs> > ${wncs_share}/wncs.bash
  DEPENDS wncs ${PROJECT_SOURCE_DIR}/scripts/gen-completion.sh
  COMMENT "bash completion from wncs --help" VERBATIM)
set(wncs_doc_outputs ${wncs_share}/wncs.bash)
find_program(HELP2MAN help2man)
if(HELP2MAN)
  add_custom_command(OUTPUT ${wncs_share}/wncs.1
    COMMAND ${CMAKE_COMMAND} -E make_directory ${wncs_share}
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/gen-manpage.sh $<TARGET_FILE:wncs> ${wncs_share}/wncs.1
    DEPENDS wncs ${PROJECT_SOURCE_DIR}/scripts/gen-manpage.sh
    COMMENT "man page wncs.1 from wncs --help (help2man)" VERBATIM)
  list(APPEND wncs_doc_outputs ${wncs_share}/wncs.1)
  install(FILES ${wncs_share}/wncs.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT runtime)
else()
  message(STATUS "help2man not found: no man page (scripts/install-deps.sh installs it)")
endif()
add_custom_target(wncs_docs ALL DEPENDS ${wncs_doc_outputs})
install(FILES ${wncs_share}/wncs.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        RENAME wncs COMPONENT runtime)
