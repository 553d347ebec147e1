# ldrn_rinex: see the module's headers
