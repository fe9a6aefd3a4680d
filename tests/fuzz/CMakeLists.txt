# Fuzz targets: one per parser of outside input, each a LLVMFuzzerTestOneInput that lets only
# the parser's own error type out (anything else escaping is a finding). With EVLM_FUZZ=ON and
# clang they link libFuzzer (`fuzz_session -max_total_time=60 corpus/fuzz_session`); in the
# normal build a small driver runs each over its seed corpus, so every target and its corpus
# run in the suite.
option(EVLM_FUZZ "Build the fuzz targets with libFuzzer (needs clang)" OFF)

function(evlm_add_fuzz name)
    cmake_parse_arguments(ARG "" "" "LIBRARIES" ${ARGN})
    if(EVLM_FUZZ)
        add_executable(${name} ${name}.cpp)
        target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
        target_link_options(${name} PRIVATE -fsanitize=fuzzer)
        set(run_args -runs=0)
    else()
        add_executable(${name} ${name}.cpp corpusdriver.cpp)
        set(run_args)
    endif()
    target_link_libraries(${name} PRIVATE evlm_warnings ${ARG_LIBRARIES})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    add_test(NAME ${name}_corpus
             COMMAND ${name} ${run_args} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
endfunction()

evlm_add_fuzz(fuzz_session LIBRARIES evlm_engine)
evlm_add_fuzz(fuzz_completion LIBRARIES evlm_engine)
evlm_add_fuzz(fuzz_goal LIBRARIES evlm_engine)
evlm_add_fuzz(fuzz_model_json LIBRARIES evlm_engine)
evlm_add_fuzz(fuzz_vlm_answers LIBRARIES evlm_engine)
evlm_add_fuzz(fuzz_scene LIBRARIES evlm_robot)
evlm_add_fuzz(fuzz_detector_answers LIBRARIES evlm_robot)
evlm_add_fuzz(fuzz_camera_files LIBRARIES evlm_robot)
evlm_add_fuzz(fuzz_ur_protocols LIBRARIES evlm_robot)
evlm_add_fuzz(fuzz_urscript LIBRARIES evlm_robot)
evlm_add_fuzz(fuzz_noise_profile LIBRARIES evlm_robot)
evlm_add_fuzz(fuzz_failure_profile LIBRARIES evlm_robot)
evlm_add_fuzz(fuzz_bddl LIBRARIES evlm_robot)
# The CLI's trial-record reader is compiled in: it needs nlohmann-json alone.
evlm_add_fuzz(fuzz_trial_records)
target_sources(fuzz_trial_records PRIVATE ${PROJECT_SOURCE_DIR}/app/cli/trialrecord.cpp)
target_link_libraries(fuzz_trial_records PRIVATE nlohmann_json::nlohmann_json)
# The results window's tables.json reader is compiled in: it needs Qt Core alone.
evlm_add_fuzz(fuzz_result_cells)
target_sources(fuzz_result_cells PRIVATE ${PROJECT_SOURCE_DIR}/widgets/resultcells.cpp)
target_link_libraries(fuzz_result_cells PRIVATE Qt6::Core)
evlm_add_fuzz(fuzz_twin LIBRARIES evlm_robot)
