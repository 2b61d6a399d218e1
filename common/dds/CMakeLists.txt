# DDS layer (see common/dds)
