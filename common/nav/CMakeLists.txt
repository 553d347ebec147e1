# placeholder until the nav module lands
