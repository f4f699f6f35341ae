# Sparse 3D convolution traversability network (issue 5, D4.4 §3). libtorch is private to this
# library: public headers in include/sylva/learning are torch-free.
add_library(sylva_learning
  kernel_map.cpp conv_kernels.cpp ground.cpp voxelize.cpp augment.cpp labels.cpp label_transfer.cpp
  sparse_conv.cpp network.cpp inference.cpp classifier.cpp train.cpp)
target_include_directories(sylva_learning PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sylva_learning PUBLIC sylva_core sylva_eval PRIVATE sylva_io ${TORCH_LIBRARIES} TBB::tbb
  nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_options(sylva_learning PRIVATE -Wno-unused-parameter)
