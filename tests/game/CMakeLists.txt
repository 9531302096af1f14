# Leader-follower game, role estimator and the SIL cut-in agent.
ecodrive_add_gtest(test_game SOURCES test_game.cpp LIBS ecodrive_firmware SANITIZER_TIMEOUT 360)
ecodrive_add_gtest(test_role_estimator SOURCES test_role_estimator.cpp LIBS ecodrive_sil)
ecodrive_add_gtest(test_cutin_agent SOURCES test_cutin_agent.cpp LIBS ecodrive_sil)
ecodrive_add_gtest(test_game_mirror SOURCES test_game_mirror.cpp LIBS ecodrive_sil)
