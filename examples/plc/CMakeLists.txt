# The reference PLC program as a Modbus TCP client of `pneudrive plant` (libmodbus only: it
# knows the drive through the register map, not through the library).
add_executable(plc_abcde abcde.c)
set_target_properties(plc_abcde PROPERTIES OUTPUT_NAME abcde)
target_compile_options(plc_abcde PRIVATE ${PNEU_WARNINGS})
target_link_libraries(plc_abcde PRIVATE PkgConfig::MODBUS m)
