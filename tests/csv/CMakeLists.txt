# Every CSV the commands write parses with Python's csv module with typed columns (tests/csv/check_csv.py).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME csv.every_command_writes_typed_columns
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_csv.py $<TARGET_FILE:wncs> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(csv.every_command_writes_typed_columns PROPERTIES TIMEOUT 300)
endif()
