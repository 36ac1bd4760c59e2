target_sources(pamc_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/Take.cpp
)
