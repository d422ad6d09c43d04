# The Python module `wncs` (pybind11): a thin layer over the libraries the CLI uses. The build tree holds the
# package as it is installed (build/python/wncs/: __init__.py, the extension _wncs, the stubs), so the tests
# import it from there; `cmake --install` puts it in the interpreter's site directory (WNCS_PYTHON_INSTALL_DIR,
# below the prefix: lib/python3.X/dist-packages, on Debian's sys.path for both /usr and /usr/local), and the
# .deb carries it (component python).
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import sys; print('dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages')"
  OUTPUT_VARIABLE wncs_site_name OUTPUT_STRIP_TRAILING_WHITESPACE)
set(WNCS_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${wncs_site_name}"
    CACHE STRING "where the wncs package is installed, below the prefix")

# NO_EXTRAS: no LTO (the libraries are not LTO objects; it only slowed the link); hidden visibility set here.
pybind11_add_module(wncs_python MODULE NO_EXTRAS src/module.cpp src/common.cpp src/system.cpp src/tds.cpp
                    src/discretize.cpp src/freq.cpp src/sim.cpp src/approx.cpp src/sysid.cpp src/loop.cpp
                    src/design.cpp)
# -O1: the binding is glue (argument conversion, records); the numerics are the libraries' (-O3). It halves the
# compile time of the pybind11-heavy sources.
target_compile_options(wncs_python PRIVATE -O1)
set_target_properties(wncs_python PROPERTIES OUTPUT_NAME _wncs LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/wncs
                                             CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# A shared object needs position-independent code: the libraries it links are compiled with -fPIC when the
# module is built (their objects, not the CLI's; the CLI links the same archives).
set(wncs_python_libs wncs_tune wncs_codegen wncs_tds wncs_discretize wncs_freq wncs_sim wncs_loop wncs_approx wncs_design
                     wncs_sysid wncs_runtime_adaptor wncs_runtime wncs_core)
set_target_properties(${wncs_python_libs} PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(wncs_python PRIVATE ${wncs_python_libs} wncs_version fmt::fmt)

set(wncs_python_files wncs/__init__.py wncs/__init__.pyi wncs/tds.pyi wncs/discretize.pyi wncs/freq.pyi wncs/sim.pyi
                      wncs/approx.pyi wncs/sysid.pyi wncs/loop.pyi wncs/design.pyi
                      wncs/py.typed)
foreach(f ${wncs_python_files})
  configure_file(${f} ${CMAKE_CURRENT_BINARY_DIR}/${f} COPYONLY)
endforeach()
install(TARGETS wncs_python LIBRARY DESTINATION ${WNCS_PYTHON_INSTALL_DIR}/wncs COMPONENT python)
install(FILES ${wncs_python_files} DESTINATION ${WNCS_PYTHON_INSTALL_DIR}/wncs COMPONENT python)

if(WNCS_BUILD_TESTS)
  # pytest of Debian's interpreter (the one the module is built for); the CLI's JSON is the reference.
  add_test(NAME python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1;WNCS_EXE=$<TARGET_FILE:wncs>;WNCS_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    TIMEOUT 300)
  # The installed package (README's line) and the example figure (headless), each a ctest of its own.
  add_test(NAME python.installed_package_imports
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/install_test.sh ${PROJECT_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/install-test ${Python3_EXECUTABLE} ${WNCS_PYTHON_INSTALL_DIR})
  add_test(NAME python.example_fig9_fig12
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/fig9_fig12.py --quick
                   ${CMAKE_CURRENT_BINARY_DIR}/fig9_fig12.png)
  set_tests_properties(python.example_fig9_fig12 PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg;MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mpl"
    TIMEOUT 300)
endif()
