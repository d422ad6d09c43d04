# Docs that cannot go stale (issue 15): the transcripts ("$ wncs ..." and the output shown) of these
# documents are run with cram (Debian python3-cram) by scripts/doc_tests.py; a changed output fails here.
# Regenerate the documents' outputs with one command: scripts/update-doc-tests.sh [BUILD_DIR]
# The list: documents whose transcripts are exact (no timings, no "..." elisions: cram matches whole
# outputs; a varying line may end in " (re)" or " (glob)"; a block that cannot be exact, e.g. one needing
# files its text does not create, is marked <!-- no-doc-test -->). docs/system-file.md has no checkable
# block (its error examples need files it only describes); the other docs show no commands.
set(wncs_doc_tests README.md docs/codegen.md docs/discretization.md docs/simulation.md docs/analysis.md
                   docs/approximations.md docs/sysid.md docs/ci.md docs/design.md)
find_package(Python3 COMPONENTS Interpreter)
find_program(CRAM NAMES cram cram3)
set(docs)
foreach(d ${wncs_doc_tests})
  list(APPEND docs ${PROJECT_SOURCE_DIR}/${d})
endforeach()
if(Python3_FOUND AND CRAM)
  add_test(NAME docs.transcripts_match_the_program
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/doc_tests.py check --exe $<TARGET_FILE:wncs>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/cram ${docs})
  set_tests_properties(docs.transcripts_match_the_program PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
else()
  add_test(NAME docs.transcripts_match_the_program COMMAND sh -c "echo 'python3 or cram not found: skipped'; exit 77")
  set_tests_properties(docs.transcripts_match_the_program PROPERTIES SKIP_RETURN_CODE 77)
endif()
# for scripts/update-doc-tests.sh
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/doc_list.txt "${wncs_doc_tests}")
