ecodrive_add_gtest(test_mpc SOURCES test_mpc.cpp LIBS ecodrive_sil)
# Count every malloc made by our statically linked code (firmware included), in any build type.
target_link_options(test_mpc PRIVATE -Wl,--wrap=malloc)
