# A model file that raises a BaseException subclass (neither Exception nor SystemExit).
class Abort(BaseException):
    pass


raise Abort("stop everything")
