"""A study that declares a table and writes none: the runner must not call that a result."""

from aga_studio.contracts import PluginParams, Study, StudyContext


class ForgetfulStudy(Study):
    Params = PluginParams
    summary = "declares a table it never writes (a test fixture)"
    tables = ("promised",)

    def run(self, context: StudyContext) -> None:
        return None
