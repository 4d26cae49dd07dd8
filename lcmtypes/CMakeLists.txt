# placeholder until the message set lands
