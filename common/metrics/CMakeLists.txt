# ldrn_metrics: see the module's headers
