# rigcal::search - k-d tree nearest neighbours and GICP behind small interfaces. PCL is PRIVATE: no
# PCL type appears in a rigcal/search/ header.
rigcal_library(search DEPS rigcal::core PRIVATE_DEPS ${PCL_LIBRARIES})
target_include_directories(rigcal_search SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(rigcal_search PRIVATE ${PCL_DEFINITIONS})
rigcal_install_library(search)
