"""The coupled vehicle in one process (motor, crank, cables, shell, fluid): efficiency and design studies (sec. 7)."""
