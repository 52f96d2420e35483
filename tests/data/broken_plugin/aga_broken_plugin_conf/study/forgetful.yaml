# @package _global_
# a study that writes none of the tables it declares (test fixture)
study:
  name: forgetful
  runner: forgetful
