"""A route whose JSON body is parsed and validated in one pydantic-core call (model_validate_json).

FastAPI reads a JSON body with the standard library's json.loads, validates the Python objects, then
solves the endpoint's dependencies: about 70 us of a small request. For an endpoint whose only parameter
is one request model, a valid ``application/json`` body is validated from its bytes directly and
the endpoint called with the model. Every other request (another content type, a body the model
refuses, an empty body) takes FastAPI's own path unchanged, so error answers are FastAPI's, message
for message; tests/app/test_json_body_route.py checks both paths give the same answers.
"""

import inspect

from fastapi.routing import APIRoute
from pydantic import BaseModel, ValidationError
from starlette.requests import Request
from starlette.responses import Response

JSON_CONTENT_TYPES = (b"application/json",)


class JsonBodyRoute(APIRoute):
    """APIRoute with the direct path above, for endpoints ``async def f(req: Model) -> Response``."""

    def get_route_handler(self):
        standard = super().get_route_handler()
        params = list(inspect.signature(self.endpoint).parameters.values())
        model = self.body_field.field_info.annotation if self.body_field is not None else None
        returns = inspect.signature(self.endpoint).return_annotation
        direct = (len(params) == 1 and inspect.iscoroutinefunction(self.endpoint) and isinstance(model, type)
                  and issubclass(model, BaseModel) and isinstance(returns, type) and issubclass(returns, Response)
                  and not self.dependant.dependencies and not self.dependencies)
        if not direct:
            return standard
        endpoint = self.endpoint
        validate = model.model_validate_json

        async def handler(request: Request) -> Response:
            content_type = None
            for name, value in request.scope["headers"]:
                if name == b"content-type":
                    content_type = value
                    break
            if content_type in JSON_CONTENT_TYPES:
                body = await request.body()
                if body:
                    try:
                        value = validate(body)
                    except ValidationError:
                        return await standard(request)  # FastAPI's answer (its body is cached on the request)
                    return await endpoint(value)
            return await standard(request)

        return handler
