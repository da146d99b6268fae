# fmu/: the FMI 2.0 co-simulation importer. libzip (libzip-dev) unpacks the .fmu, expat
# (libexpat1-dev) reads modelDescription.xml, libdl loads the FMU's binary; all private.
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(EXPAT REQUIRED IMPORTED_TARGET expat)
target_link_libraries(rigdrive_fmu PRIVATE PkgConfig::LIBZIP PkgConfig::EXPAT ${CMAKE_DL_LIBS})
