# An energy plugin built outside the gibbsflock tree, against the installed package.
cmake_minimum_required(VERSION 3.22)
project(altitude_band LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(gibbsflock REQUIRED)
# gibbsflock_add_plugin builds lib gibbsflock_<name>.so with hidden visibility.
set(GIBBSFLOCK_PLUGIN_BUILD_DIR ${CMAKE_BINARY_DIR}/plugins)
gibbsflock_add_plugin(altitude_band altitude_band.cpp)
