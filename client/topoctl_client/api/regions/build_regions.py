from http import HTTPStatus
from typing import Any

import httpx

from ... import errors
from ...client import AuthenticatedClient, Client
from ...models.error_message import ErrorMessage
from ...models.regions_request import RegionsRequest
from ...models.regions_response import RegionsResponse
from ...models.validation_errors import ValidationErrors
from ...types import Response


def _get_kwargs(
    *,
    body: RegionsRequest,
) -> dict[str, Any]:
    headers: dict[str, Any] = {}

    _kwargs: dict[str, Any] = {
        "method": "post",
        "url": "/v1/regions",
    }

    _kwargs["json"] = body.to_dict()

    headers["Content-Type"] = "application/json"

    _kwargs["headers"] = headers
    return _kwargs


def _parse_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> ErrorMessage | RegionsResponse | ValidationErrors | None:
    if response.status_code == 200:
        response_200 = RegionsResponse.from_dict(response.json())

        return response_200

    if response.status_code == 413:
        response_413 = ErrorMessage.from_dict(response.json())

        return response_413

    if response.status_code == 415:
        response_415 = ErrorMessage.from_dict(response.json())

        return response_415

    if response.status_code == 422:
        response_422 = ValidationErrors.from_dict(response.json())

        return response_422

    if response.status_code == 500:
        response_500 = ErrorMessage.from_dict(response.json())

        return response_500

    if response.status_code == 503:
        response_503 = ErrorMessage.from_dict(response.json())

        return response_503

    if response.status_code == 504:
        response_504 = ErrorMessage.from_dict(response.json())

        return response_504

    if client.raise_on_unexpected_status:
        raise errors.UnexpectedStatus(response.status_code, response.content)
    else:
        return None


def _build_response(
    *, client: AuthenticatedClient | Client, response: httpx.Response
) -> Response[ErrorMessage | RegionsResponse | ValidationErrors]:
    return Response(
        status_code=HTTPStatus(response.status_code),
        content=response.content,
        headers=response.headers,
        parsed=_parse_response(client=client, response=response),
    )


def sync_detailed(
    *,
    client: AuthenticatedClient | Client,
    body: RegionsRequest,
) -> Response[ErrorMessage | RegionsResponse | ValidationErrors]:
    """Build the position regions from the central node's reports

     One region per node (in the order of ``nodes``), in the shape ``problem.regions`` takes.

    Each report's age, the hop delays along the shortest path from the central node and the
    error bound of the estimator give an intersection of balls that contains the node's
    position now, under the estimator's premises (see the module `solvers.regions`).

    Args:
        body (RegionsRequest): The central node's view: its position, the report table, the base
            links, the delays.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorMessage | RegionsResponse | ValidationErrors]
    """

    kwargs = _get_kwargs(
        body=body,
    )

    response = client.get_httpx_client().request(
        **kwargs,
    )

    return _build_response(client=client, response=response)


def sync(
    *,
    client: AuthenticatedClient | Client,
    body: RegionsRequest,
) -> ErrorMessage | RegionsResponse | ValidationErrors | None:
    """Build the position regions from the central node's reports

     One region per node (in the order of ``nodes``), in the shape ``problem.regions`` takes.

    Each report's age, the hop delays along the shortest path from the central node and the
    error bound of the estimator give an intersection of balls that contains the node's
    position now, under the estimator's premises (see the module `solvers.regions`).

    Args:
        body (RegionsRequest): The central node's view: its position, the report table, the base
            links, the delays.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorMessage | RegionsResponse | ValidationErrors
    """

    return sync_detailed(
        client=client,
        body=body,
    ).parsed


async def asyncio_detailed(
    *,
    client: AuthenticatedClient | Client,
    body: RegionsRequest,
) -> Response[ErrorMessage | RegionsResponse | ValidationErrors]:
    """Build the position regions from the central node's reports

     One region per node (in the order of ``nodes``), in the shape ``problem.regions`` takes.

    Each report's age, the hop delays along the shortest path from the central node and the
    error bound of the estimator give an intersection of balls that contains the node's
    position now, under the estimator's premises (see the module `solvers.regions`).

    Args:
        body (RegionsRequest): The central node's view: its position, the report table, the base
            links, the delays.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        Response[ErrorMessage | RegionsResponse | ValidationErrors]
    """

    kwargs = _get_kwargs(
        body=body,
    )

    response = await client.get_async_httpx_client().request(**kwargs)

    return _build_response(client=client, response=response)


async def asyncio(
    *,
    client: AuthenticatedClient | Client,
    body: RegionsRequest,
) -> ErrorMessage | RegionsResponse | ValidationErrors | None:
    """Build the position regions from the central node's reports

     One region per node (in the order of ``nodes``), in the shape ``problem.regions`` takes.

    Each report's age, the hop delays along the shortest path from the central node and the
    error bound of the estimator give an intersection of balls that contains the node's
    position now, under the estimator's premises (see the module `solvers.regions`).

    Args:
        body (RegionsRequest): The central node's view: its position, the report table, the base
            links, the delays.

    Raises:
        errors.UnexpectedStatus: If the server returns an undocumented status code and Client.raise_on_unexpected_status is True.
        httpx.TimeoutException: If the request takes longer than Client.timeout.

    Returns:
        ErrorMessage | RegionsResponse | ValidationErrors
    """

    return (
        await asyncio_detailed(
            client=client,
            body=body,
        )
    ).parsed
