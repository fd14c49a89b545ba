# Every notebook of examples/ executed as CI does it (jupyter nbconvert --execute) on a copy in
# the build tree, so that what it writes (out/...) stays there and the committed outputs are
# untouched.
foreach(_nb 01_quickstart 02_paper_fig5 03_custom_ris_layout 04_physics_vs_model)
  add_test(NAME notebook_${_nb}
    COMMAND ${CMAKE_COMMAND} -DPYTHON=${Python3_EXECUTABLE}
      -DNOTEBOOK=${PROJECT_SOURCE_DIR}/examples/${_nb}.ipynb
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${_nb}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_notebook.cmake)
  set_tests_properties(notebook_${_nb} PROPERTIES
    ENVIRONMENT "PYTHONPATH=${SKYRELAY_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;PYDEVD_DISABLE_FILE_VALIDATION=1"
    TIMEOUT 300)
endforeach()
