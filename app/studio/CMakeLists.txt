add_executable(pamc-studio main.cpp ScreenshotPages.cpp ScreenshotPages.h StudioOptions.cpp StudioOptions.h)
target_link_libraries(pamc-studio PRIVATE pamc::ui pamc_warnings)
target_compile_definitions(pamc-studio PRIVATE PAMC_VERSION="${PROJECT_VERSION}")
install(TARGETS pamc-studio)
