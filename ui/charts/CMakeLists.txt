# pamc::charts: the comparison report's figures (the paper's figures 8 and 9) as Qt Charts, for
# the studio's comparison page and for `pamc-cli report` (PNG on the offscreen platform). Qt
# Widgets and Qt Charts only, no VTK; built with the project whether or not PAMC_BUILD_UI is on.
add_library(pamc_charts
  include/pamc/ui/charts/ComparisonCharts.h
  src/ComparisonCharts.cpp
)
add_library(pamc::charts ALIAS pamc_charts)
set_target_properties(pamc_charts PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(pamc_charts PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(pamc_charts
  PUBLIC pamc::core Qt6::Widgets Qt6::Charts
  PRIVATE pamc_warnings)
