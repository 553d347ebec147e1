# rtk engine
