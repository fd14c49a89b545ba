# cmake -DPYTHON=... -DNOTEBOOK=x.ipynb -DWORK_DIR=dir -P run_notebook.cmake
# Copies the notebook into WORK_DIR and executes it there with nbconvert (cells run in WORK_DIR);
# fails if any cell raises.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
get_filename_component(_name ${NOTEBOOK} NAME)
file(COPY ${NOTEBOOK} DESTINATION ${WORK_DIR})
execute_process(
  COMMAND ${PYTHON} -m jupyter nbconvert --to notebook --execute --inplace
    --ExecutePreprocessor.timeout=240 ${WORK_DIR}/${_name}
  WORKING_DIRECTORY ${WORK_DIR}
  RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "${_name}: nbconvert --execute failed (${_rc})")
endif()
