# Install rules, the exported CMake package (find_package(wncs) -> wncs::core, wncs::tds, ...) and the
# pkg-config file. Included once, at the end of the top-level CMakeLists.txt, after every module's
# add_subdirectory(): it finds the modules itself, so a new lib/<name> with a wncs_<name> library target
# is installed and exported with no line in its own CMakeLists.txt.
#
# What it does, for every library target named wncs_* defined under lib/ (and the non-imported targets
# they link to, e.g. wncs_suitesparse):
#  - EXPORT_NAME = the name without "wncs_" (so the consumer writes wncs::tds);
#  - its public include folders become $<BUILD_INTERFACE:...> plus $<INSTALL_INTERFACE:include>, and each
#    is installed to ${CMAKE_INSTALL_INCLUDEDIR} (the headers live in include/wncs/<module>/);
#  - the archive goes to ${CMAKE_INSTALL_LIBDIR}, the export set to ${CMAKE_INSTALL_LIBDIR}/cmake/wncs.
include(GNUInstallDirs)
# `cmake --install` and cpack install what was built; they do not build `all` first (with the tests,
# firmware and benchmarks that would take minutes; the tests/install checks run after the build anyway).
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)
include(CMakePackageConfigHelpers)

# Every target defined in `dir` and its subdirectories.
function(wncs_collect_targets dir out)
  get_property(here DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  get_property(subs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(sub ${subs})
    wncs_collect_targets(${sub} more)
    list(APPEND here ${more})
  endforeach()
  set(${out} ${here} PARENT_SCOPE)
endfunction()

# The wncs_* libraries of lib/, then (transitively) every non-imported library target they link to.
set(wncs_install_libs)
get_property(wncs_top_subdirs DIRECTORY ${PROJECT_SOURCE_DIR} PROPERTY SUBDIRECTORIES)
foreach(sub ${wncs_top_subdirs})
  if(sub MATCHES "^${PROJECT_SOURCE_DIR}/lib/")
    wncs_collect_targets(${sub} targets)
    foreach(t ${targets})
      get_target_property(type ${t} TYPE)
      if(t MATCHES "^wncs_" AND type MATCHES "^(STATIC|SHARED|INTERFACE)_LIBRARY$")
        list(APPEND wncs_install_libs ${t})
      endif()
    endforeach()
  endif()
endforeach()
set(wncs_queue ${wncs_install_libs})
set(wncs_pkgconfig_targets)  # PkgConfig::X imported targets the libraries link to (recreated by wncsConfig.cmake)
while(wncs_queue)
  list(POP_FRONT wncs_queue t)
  get_target_property(deps ${t} INTERFACE_LINK_LIBRARIES)
  get_target_property(type ${t} TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    get_target_property(priv ${t} LINK_LIBRARIES)
    if(priv)
      list(APPEND deps ${priv})
    endif()
  endif()
  foreach(d ${deps})
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" d "${d}")
    if(d MATCHES "^PkgConfig::(.*)$")  # (imported in a subdirectory: not visible here as a target)
      list(APPEND wncs_pkgconfig_targets ${CMAKE_MATCH_1})
    elseif(TARGET ${d})
      get_target_property(imported ${d} IMPORTED)
      get_target_property(alias ${d} ALIASED_TARGET)
      if(NOT imported AND NOT alias AND NOT d IN_LIST wncs_install_libs)
        list(APPEND wncs_install_libs ${d})
        list(APPEND wncs_queue ${d})
      endif()
    endif()
  endforeach()
endwhile()

list(REMOVE_DUPLICATES wncs_pkgconfig_targets)
# pkg_check_modules(<PREFIX> IMPORTED_TARGET <module>) calls for wncsConfig.cmake: the module of a prefix
# is its lower-case name unless listed here.
set(wncs_pkgconfig_module_TOMLPP tomlplusplus)
set(WNCS_FIND_PKGCONFIG "")
set(wncs_pc_private "")
foreach(prefix ${wncs_pkgconfig_targets})
  set(module ${wncs_pkgconfig_module_${prefix}})
  if(NOT module)
    string(TOLOWER ${prefix} module)
  endif()
  string(APPEND WNCS_FIND_PKGCONFIG
         "if(NOT TARGET PkgConfig::${prefix})\n  pkg_check_modules(${prefix} REQUIRED IMPORTED_TARGET ${module})\nendif()\n")
  if(NOT module STREQUAL "tomlplusplus")  # in Requires: below
    string(APPEND wncs_pc_private " -l${module}")
  endif()
endforeach()

set(wncs_header_dirs)
foreach(t ${wncs_install_libs})
  string(REGEX REPLACE "^wncs_" "" short ${t})
  set_target_properties(${t} PROPERTIES EXPORT_NAME ${short})
  get_target_property(incs ${t} INTERFACE_INCLUDE_DIRECTORIES)
  if(incs)
    set(wrapped)
    set(in_tree FALSE)
    foreach(dir ${incs})
      if(dir MATCHES "^\\$<" OR NOT IS_ABSOLUTE "${dir}")
        list(APPEND wrapped "${dir}")  # already a generator expression: leave it to its author
      elseif(dir MATCHES "^(${PROJECT_SOURCE_DIR}|${PROJECT_BINARY_DIR})/")
        list(APPEND wrapped "$<BUILD_INTERFACE:${dir}>")
        list(APPEND wncs_header_dirs ${dir})
        set(in_tree TRUE)
      else()
        list(APPEND wrapped "${dir}")  # a system folder (e.g. /usr/include/suitesparse)
      endif()
    endforeach()
    if(in_tree)
      list(APPEND wrapped "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
    endif()
    set_target_properties(${t} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${wrapped}")
  endif()
endforeach()
list(REMOVE_DUPLICATES wncs_header_dirs)

install(TARGETS ${wncs_install_libs} EXPORT wncsTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT devel
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT devel
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(dir ${wncs_header_dirs})
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT devel
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
endforeach()

set(wncs_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/wncs)
install(EXPORT wncsTargets NAMESPACE wncs:: DESTINATION ${wncs_cmake_dir} COMPONENT devel)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/wncsConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/wncsConfig.cmake INSTALL_DESTINATION ${wncs_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/wncsConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/wncsConfig.cmake ${PROJECT_BINARY_DIR}/wncsConfigVersion.cmake
        DESTINATION ${wncs_cmake_dir} COMPONENT devel)

# pkg-config: one package "wncs" with every module's archive, most dependent first (a static link needs
# that order), and the system libraries the archives need.
set(wncs_pc_order)
set(wncs_pending ${wncs_install_libs})
while(wncs_pending)
  set(progress FALSE)
  foreach(t ${wncs_pending})
    # t may go next when no other pending target links to it.
    set(needed FALSE)
    foreach(u ${wncs_pending})
      if(NOT u STREQUAL t)
        get_target_property(udeps ${u} INTERFACE_LINK_LIBRARIES)
        get_target_property(utype ${u} TYPE)
        if(NOT utype STREQUAL "INTERFACE_LIBRARY")
          get_target_property(upriv ${u} LINK_LIBRARIES)
          list(APPEND udeps ${upriv})
        endif()
        if("${udeps}" MATCHES "(^|;|:)${t}(>|;|$)")
          set(needed TRUE)
        endif()
      endif()
    endforeach()
    if(NOT needed)
      list(APPEND wncs_pc_order ${t})
      list(REMOVE_ITEM wncs_pending ${t})
      set(progress TRUE)
      break()
    endif()
  endforeach()
  if(NOT progress)
    list(APPEND wncs_pc_order ${wncs_pending})
    break()
  endif()
endwhile()
set(wncs_pc_libs "")
foreach(t ${wncs_pc_order})
  get_target_property(type ${t} TYPE)
  if(NOT type STREQUAL "INTERFACE_LIBRARY")
    string(APPEND wncs_pc_libs " -l${t}")
  endif()
endforeach()
foreach(lib ${UMFPACK_LIBRARY} ${AMD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
  get_filename_component(name ${lib} NAME_WE)
  string(REGEX REPLACE "^lib" "" name ${name})
  string(APPEND wncs_pc_private " -l${name}")
endforeach()
if(" ${wncs_pc_private} " MATCHES " -lsimavr ")
  string(APPEND wncs_pc_private " -lelf")  # libsimavr's own dependency (its .pc lists none)
endif()
string(APPEND wncs_pc_private " -lm -pthread")
# prefix relative to the .pc file, so the same file works in the .deb (/usr) and in any --prefix
file(RELATIVE_PATH WNCS_PC_PREFIX_REL /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" WNCS_PC_PREFIX_REL "${WNCS_PC_PREFIX_REL}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/wncs.pc.in ${PROJECT_BINARY_DIR}/wncs.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/wncs.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT devel)

# The program, its bash completion and man page (cmake/docs.cmake builds those two), the docs and examples.
if(TARGET wncs)
  install(TARGETS wncs RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endif()
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples COMPONENT runtime)
