# A project outside pma that uses its installed cores through find_package(pma) (tests/install: install_find_package).
cmake_minimum_required(VERSION 3.25)
project(pma_consumer LANGUAGES CXX)
find_package(pma 0.1 REQUIRED)
add_executable(consumer main.cpp)
# pma::episode brings plant, controller, disturb and metrics with it; pma::optimizer brings NLopt.
target_link_libraries(consumer PRIVATE pma::episode pma::optimizer)
