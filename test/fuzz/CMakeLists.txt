# The adversarial campaign against pcl_ipd_reconstruct: generated hostile files, clouds and
# options; no crash, no hang, a clean mesh or a clear error for each.
set(PCL_IPD_FUZZ_CASE_SECONDS 60 CACHE STRING "Time limit per fuzz campaign case, seconds")
add_executable(fuzz_campaign fuzz_campaign.cpp fuzz_cases.cpp)
target_link_libraries(fuzz_campaign PRIVATE pcl_ipd_test_support)
target_compile_options(fuzz_campaign PRIVATE ${PCL_IPD_WARNINGS})

# 2 GiB per case; none under the sanitizers (see fuzz_campaign.cpp).
if(PCL_IPD_SANITIZE)
  set(PCL_IPD_FUZZ_MEMORY_MIB 0)
else()
  set(PCL_IPD_FUZZ_MEMORY_MIB 2048)
endif()
if(TARGET pcl_ipd_reconstruct)
  add_test(NAME fuzz_campaign
    COMMAND fuzz_campaign $<TARGET_FILE:pcl_ipd_reconstruct> ${CMAKE_CURRENT_BINARY_DIR}/scratch
            ${PCL_IPD_TEST_DATA_DIR} 1 ${PCL_IPD_FUZZ_CASE_SECONDS} ${PCL_IPD_FUZZ_MEMORY_MIB})
  set_tests_properties(fuzz_campaign PROPERTIES TIMEOUT 1200)
endif()
