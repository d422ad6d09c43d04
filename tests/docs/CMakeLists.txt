# Docs that cannot go stale: the transcripts ("$ wncs ..." and the output shown) of these
# documents are run with cram (Debian python3-cram) by scripts/doc_tests.py; a changed output fails here.
# Regenerate the documents' outputs with one command: scripts/update-doc-tests.sh [BUILD_DIR]
# The list: documents whose transcripts are exact (no timings, no "..." elisions: cram matches whole
# outputs; a varying line may end in " (re)" or " (glob)"; a block that cannot be exact, e.g. one needing
# files its text does not create, is marked <!-- no-doc-test -->). docs/system-file.md has no checkable
# block (its error examples need files it only describes); the other docs show no commands.
set(wncs_doc_tests README.md docs/codegen.md docs/discretization.md docs/simulation.md docs/analysis.md
                   docs/approximations.md docs/sysid.md docs/ci.md docs/design.md docs/protocol.md)
find_package(Python3 COMPONENTS Interpreter)
find_program(CRAM NAMES cram cram3)
# One ctest per document, docs.<name> (docs.README, docs.codegen, ...): they run in parallel and a failure names
# its document. Each has its own work folder, since the check empties it first.
foreach(d ${wncs_doc_tests})
  get_filename_component(name ${d} NAME_WE)
  if(Python3_FOUND AND CRAM)
    add_test(NAME docs.${name}
             COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/doc_tests.py check --exe $<TARGET_FILE:wncs>
                     --work ${CMAKE_CURRENT_BINARY_DIR}/cram/${name} ${PROJECT_SOURCE_DIR}/${d})
    set_tests_properties(docs.${name} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  else()
    add_test(NAME docs.${name} COMMAND sh -c "echo 'python3 or cram not found: skipped'; exit 77")
    set_tests_properties(docs.${name} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endforeach()
# for scripts/update-doc-tests.sh
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/doc_list.txt "${wncs_doc_tests}")
