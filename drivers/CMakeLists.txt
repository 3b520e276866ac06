# drivers/: wire protocols and devices. One library per concern:
#   protocol  — pure codecs: 3DM-GX2 packets, CAN frames, CANopen balancer, cardan kinematics
#   session   — session folder files (imu.log, can.log, truth.csv), streaming
#   gx2       — the 3DM-GX2 host driver over a serial port (Boost.Asio)
#   balancer  — CAN endpoints (socketcan:, unix:) and the CANopen balancer node logic
#   toolctl   — the tool controller's Modbus client (libmodbus)
foreach(part protocol session gx2 balancer toolctl)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
