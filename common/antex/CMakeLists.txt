# ldrn_antex: see the module's headers
