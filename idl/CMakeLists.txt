# IDL types
