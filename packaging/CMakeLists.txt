# Installs what a studio PC needs besides the two binaries (their install rules sit next to
# their targets in app/ and app/studio/) and builds the Debian package with CPack:
#   cmake --install build --prefix /opt/pamc      # or
#   cpack --config build/CPackConfig.cmake -G DEB  # -> pamc-studio_<version>_<arch>.deb
# The studio's resources (resources/studio/) are compiled into pamc-studio as Qt resources
# (ui/CMakeLists.txt), so nothing else has to be installed for the app to start.
include(GNUInstallDirs)

if(PAMC_BUILD_UI)
  install(FILES pamc-studio.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES icons/pamc-studio.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
  # The usual hicolor PNG sizes, rasterised from the SVG at build time (Qt SVG, a build
  # dependency only: the package ships the PNGs).
  find_package(Qt6 REQUIRED COMPONENTS Gui Svg)
  add_executable(pamc-render-icons tools/render-icons.cpp)
  target_link_libraries(pamc-render-icons PRIVATE Qt6::Gui Qt6::Svg pamc_warnings)
  set(pamc_icon_sizes 16 22 24 32 48 64 128 256 512)
  set(pamc_icon_dir ${CMAKE_CURRENT_BINARY_DIR}/icons)
  set(pamc_icon_pngs)
  foreach(size IN LISTS pamc_icon_sizes)
    list(APPEND pamc_icon_pngs ${pamc_icon_dir}/${size}x${size}/pamc-studio.png)
    install(FILES ${pamc_icon_dir}/${size}x${size}/pamc-studio.png
            DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/${size}x${size}/apps)
  endforeach()
  add_custom_command(OUTPUT ${pamc_icon_pngs}
                     COMMAND pamc-render-icons ${CMAKE_CURRENT_SOURCE_DIR}/icons/pamc-studio.svg ${pamc_icon_dir}
                             ${pamc_icon_sizes}
                     DEPENDS pamc-render-icons icons/pamc-studio.svg
                     COMMENT "Rasterising the application icon")
  add_custom_target(pamc-icons ALL DEPENDS ${pamc_icon_pngs})
  configure_file(io.pamc.Studio.metainfo.xml.in ${CMAKE_CURRENT_BINARY_DIR}/io.pamc.Studio.metainfo.xml @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/io.pamc.Studio.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
endif()

set(CPACK_PACKAGE_NAME pamc-studio)
set(CPACK_PACKAGE_VENDOR "PAMC Studio developers")
set(CPACK_PACKAGE_CONTACT "PAMC Studio developers")  # Maintainer; no project address exists yet
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_GENERATOR DEB)
set(CPACK_STRIP_FILES ON)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # pamc-studio_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# The summary (PROJECT_DESCRIPTION) becomes the first line.
string(CONCAT CPACK_DEBIAN_PACKAGE_DESCRIPTION
       "PAMC Studio calibrates a camera robot (Realman RM65) against an optical tracker "
       "(Atracsys fusionTrack) with the PAMC hand-eye method, shows the scene in 3D and "
       "teleoperates the robot from the tracker. pamc-cli is its headless command line.")
# VTK loads OpenGL through GLX at run time (dlopen), which dpkg-shlibdeps cannot see.
set(pamc_runtime_gl "libgl1, libglx-mesa0, libgl1-mesa-dri")
find_program(PAMC_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(PAMC_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "${pamc_runtime_gl}")
else()
  # Debian 12's packages for the libraries the binaries link (ui/CMakeLists.txt lists the
  # VTK modules; all of them are in libvtk9.1).
  string(CONCAT CPACK_DEBIAN_PACKAGE_DEPENDS
         "libc6, libstdc++6, libgcc-s1, libqt6core6, libqt6network6, libqt6gui6, libqt6widgets6, "
         "libqt6opengl6, libqt6openglwidgets6, libqt6charts6, libvtk9.1, libfcl0.7, libccd2, liburdfdom-model3.0, libconsole-bridge1.0, ${pamc_runtime_gl}")
endif()

include(CPack)
