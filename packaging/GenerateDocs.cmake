# cmake -DEXE=graspforge -DMAN=out.1 -DCOMPLETION=out.bash -DGZIP=gzip -P GenerateDocs.cmake
# Runs the built graspforge to print its man page and bash completion, and compresses the man
# page (gzip -9n, as Debian policy asks: best compression, no name or timestamp).
foreach(var EXE MAN COMPLETION GZIP)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "GenerateDocs.cmake: ${var} is not set")
  endif()
endforeach()

execute_process(COMMAND ${EXE} --print-man OUTPUT_FILE ${MAN} RESULT_VARIABLE rc
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "graspforge --print-man failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${EXE} --print-completion bash OUTPUT_FILE ${COMPLETION}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "graspforge --print-completion bash failed (${rc}): ${err}")
endif()
execute_process(COMMAND ${GZIP} -9nc ${MAN} OUTPUT_FILE ${MAN}.gz RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "gzip ${MAN} failed (${rc})")
endif()
