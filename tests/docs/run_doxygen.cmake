# Builds the API reference (docs/Doxyfile) into a scratch folder with every warning an error: an undocumented
# parameter of a documented function, a broken link or reference fails the test.
file(READ ${UVS_SOURCE_DIR}/docs/Doxyfile config)
string(APPEND config "\nOUTPUT_DIRECTORY = ${WORK_DIR}\nWARN_AS_ERROR = FAIL_ON_WARNINGS\n")
file(WRITE ${WORK_DIR}.Doxyfile "${config}")
execute_process(COMMAND ${DOXYGEN} ${WORK_DIR}.Doxyfile WORKING_DIRECTORY ${UVS_SOURCE_DIR}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc)
  message(FATAL_ERROR "doxygen docs/Doxyfile: ${err}")
endif()
